# %% [markdown]
# # rwiv results as labelled data
#
# A notebook-style walk-through (each `# %%` is a cell; run it in Jupyter,
# VS Code, or as a script): a small sweep as a pandas DataFrame, one
# simulation as an xarray Dataset saved to netCDF, and plots from both.
#
#     .venv/bin/python examples/labelled_results.py [--out docs/figures]
#
# Needs the extras: `pip install rwiv[xarray]` (xarray and pandas) and
# matplotlib. The tables are rwiv's calibrated surrogates.

# %%
import argparse
import pathlib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import xarray as xr  # noqa: E402

import rwiv  # noqa: E402

ap = argparse.ArgumentParser()
ap.add_argument("--out", default="docs/figures")
args, _ = ap.parse_known_args()
out = pathlib.Path(args.out)
out.mkdir(parents=True, exist_ok=True)

p = rwiv.Params()
p.cable.elements = 30
p.simulation.duration_s = 120.0

# %% [markdown]
# ## A small sweep as a DataFrame
# Progress shows as a bar on a terminal or in Jupyter (tqdm); `progress=False`
# turns it off.

# %%
table = rwiv.sweep(p, np.arange(8.0, 11.5, 0.5), progress=False)
df = table.to_pandas()
print(df[["wind_speed_mps", "case", "peak_midspan_m", "steady_midspan_m", "settled", "method", "status"]])
print(df.dtypes[["case", "n_rhs", "settled", "status"]])
wide = df.pivot(index="wind_speed_mps", columns="case", values="steady_midspan_m")
print(wide)

# %% [markdown]
# ## One simulation as an xarray Dataset, saved to netCDF

# %%
sim = rwiv.simulate(p, 9.0, control="passive")
print(sim.status, sim.message)
ds = sim.to_xarray()
print(ds)
path = out / "passive_9mps.nc"
ds.to_netcdf(path, engine="scipy")

# %% [markdown]
# ## Plots from the saved file: a midspan record and the cable's envelope

# %%
back = xr.open_dataset(path, engine="scipy")
fig, (a1, a2) = plt.subplots(2, 1, figsize=(8, 6.5))
back.midspan.plot(ax=a1)
a1.set_title(f"{back.attrs['case']} at {back.attrs['wind_speed_mps']} m/s ({back.attrs['method']})")
envelope = np.abs(back.displacement.where(back.time >= 90.0)).max("time")
envelope.plot(ax=a2, marker="o", ms=3)
a2.set_ylabel("max |u - u_s| over the last 30 s [m]")
a2.set_title("deflection envelope along the cable")
fig.tight_layout()
fig.savefig(out / "labelled_results.png", dpi=120)
back.close()
print(f"wrote {path} and {out / 'labelled_results.png'}")
