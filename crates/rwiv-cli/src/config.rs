//! Reading the config file and the data tables (parsed by rwiv-core's
//! [`StudyConfig`]); the commented template of `rwiv init`.

use std::path::Path;

use rwiv_core::{AeroCoefficients, AeroData, RivuletEquilibrium, StudyConfig};

/// Reads a config file; relative `[data]` paths are resolved against its folder.
pub fn read_config(path: &Path) -> Result<StudyConfig, String> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| format!("cannot read config `{}`: {e}", path.display()))?;
    let base = path.parent().unwrap_or(Path::new("."));
    StudyConfig::from_toml(&text, &path.display().to_string())
        .map(|c| c.resolve_paths(base))
        .map_err(|e| e.to_string())
}

/// The tables: the user's files where given, else the shipped surrogates.
pub fn load_data(aero: Option<&Path>, equilibrium: Option<&Path>) -> Result<AeroData, String> {
    let read = |p: &Path| {
        std::fs::read_to_string(p).map_err(|e| format!("cannot read table `{}`: {e}", p.display()))
    };
    let coefficients = match aero {
        Some(p) => AeroCoefficients::from_csv(&p.display().to_string(), &read(p)?)
            .map_err(|e| e.to_string())?,
        None => AeroCoefficients::default_surrogate(),
    };
    let equilibrium = match equilibrium {
        Some(p) => RivuletEquilibrium::from_csv(&p.display().to_string(), &read(p)?)
            .map_err(|e| e.to_string())?,
        None => RivuletEquilibrium::default_surrogate(),
    };
    Ok(AeroData {
        coefficients,
        equilibrium,
    })
}

/// The commented config of `rwiv init`: every field at its default (the test
/// `init_template_parses_to_the_defaults` keeps it in step with `Params::default()`).
pub const TEMPLATE: &str = r#"# rwiv configuration: every parameter at its default (the paper's Table 1).
# Use it with `rwiv simulate --config rwiv.toml ...` or `rwiv sweep --config rwiv.toml ...`;
# command-line flags override the values here.

[cable]
length = 150.0            # L [m], chord length; [0.1, 5000]
diameter = 0.140          # D [m], diameter (radius R = D/2); [1e-3, 2] and < L/10
tension = 1.147e6         # T [N]; > 0, with f1 = sqrt(T/mu)/2L in [0.01, 100] Hz
mass_per_length = 51.0    # mu [kg/m]; [1e-3, 1e4]
damping_ratio = 0.005     # zeta_s [-], structural damping of modes 1 and 2 (Rayleigh); [0, 1)
elements = 50             # N [-], linear finite elements (N-1 free nodes); 2..2000

[wind]
inclination_deg = 45.0    # alpha [deg], cable inclination; [0, 90]
yaw_deg = 45.0            # beta [deg], yaw of the wind from the normal of the cable plane (0: across it); [-90, 90]
influence_factor = 0.4    # epsilon [-], influence factor on the wind angle (Eq. 7); [0, 1]
air_density = 1.25        # rho [kg/m^3]; [0, 10] (0 = no aerodynamic load)

[rivulet]
damping_ratio = 10.0      # zeta_r [-]; [0, 1000]
damping_exponent = 1.0    # alpha_r [-]: 0 viscous, 1 fluid damping; [0, 4]
# frequency_rad_s = 3.14  # omega_r [rad/s]; default: the FE model's first circular frequency

[damper]
position_m = 3.0          # a [m] from the lower support, through its element's shape functions; (0, L)
coefficient = "optimal"   # c [N s/m] up to 1000 x the mode-1 optimum, or "optimal" = Krenk:
                          # sqrt(T mu) L / (n pi a), a = distance to the nearer support
target_mode = 1           # n [-], mode the optimal damper is tuned to; 1..N-1
snap_to_node = false      # true: damper and actuator at the nearest free node instead (results depend on N)

[control]
# The active modal controller (pole placement on the linearised system, Eq. 12).
rivulet_velocity_std = 0.01   # sigma [rad/s] of the stochastic linearisation of the rivulet damping; [0, 100]
modes = [1]                   # controlled cable mode numbers, or "unstable" (every pair with Re > 0)
target_damping_ratio = 0.005  # closed-loop zeta of each controlled mode (or a list, one per mode); (-1, 1)
only_add_damping = true       # leave modes already damped beyond the target alone
# target_poles = [[-0.02, 3.1], [-0.02, -3.1]]  # explicit closed-loop poles [re, im], re < 0, instead of zeta
# actuator_position_m = 3.0   # [m] from the lower support; default: damper.position_m
design = "modal"              # the gain: "modal" (Eq. 12), "lqr" ([control.lqr]) or "given" (control.gain)
model = "full"                # designed on "full" (cable + rivulet, Eq. 11) or "cable" (the rivulet's load
                              # left out: an unknown force to the observer; robust to the rivulet model)
feedback = "state"            # "state" (every state measured) or "observer" (Kalman filter on [[control.sensor]])
# gain = [...]                # with design = "given": 4N - 2 entries, layout [u, theta, u', theta'] (or --gain FILE)
# schedule = "fixed"         # "per-wind-speed" (redesign at every U0) or "fixed"; default: fixed iff U_d is given
# design_wind_speed_mps = 9.0 # design once at U_d and keep the gain fixed; default: redesign at every U0
# force_limit_n = 5000.0      # |f| <= f_max [N]; default: unlimited
# actuator_time_constant_s = 0.05  # first-order actuator lag tau [s]; default: none

[control.lqr]
force_weight = 1e-6           # R [m/N] on f^2 (the state weight Q is twice the cable energy); > 0
rivulet_weight = 1.0          # q_theta [J/rad^2] on each rivulet angle; >= 0
rivulet_rate_weight = 0.0     # q_theta_dot [J s^2/rad^2] on each rivulet rate; >= 0

[control.observer]
process_noise = 1.0           # s_w [N/m sqrt(s)], white distributed force on the cable (QN = s_w^2 M0 / mu); > 0
rivulet_process_noise = 1.0   # s_theta [rad/s^2 sqrt(s)], unmodelled rivulet forcing; >= 0
sensor_bandwidth_hz = 50.0    # B [Hz]: RN = noise_std^2 / (2 B); > 0

# Sensors of the observer (feedback = "observer"), as many entries as sensors:
# [[control.sensor]]
# quantity = "velocity"       # "displacement" [m], "velocity" [m/s] or "acceleration" [m/s^2]
# position_m = 3.0            # [m] from the lower support; (0, L)
# noise_std = 0.001           # [SI unit of the quantity]; default 1 mm, 1 mm/s or 0.01 m/s^2

[initial]
perturbation_m = 0.005    # [m], midspan amplitude of the mode-shape perturbation; |a| <= max_displacement_ratio L
perturbation_mode = 1     # n [-], perturbed cable mode, shape sin(n pi x / L); 1..N-1
from_static = true        # start from the static deflection under the mean wind
rivulet_angle_rad = 0.0   # theta(0) [rad], relative to theta0; [-pi, pi]

[solver]
method = "auto"           # "auto" (ROS34PW2 for the bare cable and the damper, DOPRI5 for active control), "dopri5", "ros34pw2"
rtol = 5e-5               # relative tolerance; [1e-13, 1) (5e-5: the sweep's amplitudes within 0.5 % of rtol 1e-9)
atol = 1e-9               # absolute tolerance [m, rad, m/s, rad/s]; [1e-15, 1]
max_steps = 20000000      # largest number of steps per simulation
# max_step_s = 0.01       # [s], largest step; >= duration / max_steps; default: none

[simulation]
duration_s = 600.0        # [s], simulated time; > 0
output_interval_s = 0.02  # [s], output sampling (dense output); (0, duration]
# The model's validity: a run beyond these limits ends as `diverged`.
max_displacement_ratio = 0.05   # largest |u - u_s| at any node, as a fraction of L; (0, 1]
max_time_outside_table_s = 1.0  # [s] an angle of attack may stay outside the aero table; >= 0
max_record_mib = 2048.0         # [MiB], largest record kept in memory; [1, 1048576]

[data]
# Your own tables, in the format of the shipped ones (paths relative to this file).
# The defaults are calibrated surrogates built into rwiv, not measured data.
# aero = "aero_coefficients.csv"                 # header phi_deg,cl,cd
# rivulet_equilibrium = "rivulet_equilibrium.csv" # header u0_mps,theta0_deg
"#;

/// A gain row from a file: `.npy` (float64, 1-D or a single row or column) or
/// text (numbers separated by commas, spaces or new lines; `#` starts a
/// comment). Length and finiteness are checked by rwiv-core's validation.
pub fn read_gain(path: &Path) -> Result<Vec<f64>, String> {
    let bytes =
        std::fs::read(path).map_err(|e| format!("cannot read --gain `{}`: {e}", path.display()))?;
    let name = path.display();
    if bytes.starts_with(b"\x93NUMPY") {
        return read_npy(&bytes).map_err(|e| format!("--gain `{name}`: {e}"));
    }
    let text = String::from_utf8(bytes)
        .map_err(|_| format!("--gain `{name}`: neither a .npy file nor UTF-8 text"))?;
    let mut gain = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let line = line.split('#').next().unwrap_or("");
        for tok in line
            .split([',', ' ', '\t', ';'])
            .filter(|t| !t.trim().is_empty())
        {
            let tok = tok.trim().trim_start_matches('\u{feff}');
            let v: f64 = tok
                .parse()
                .map_err(|_| format!("--gain `{name}` line {}: `{tok}` is not a number", i + 1))?;
            gain.push(v);
        }
    }
    if gain.is_empty() {
        return Err(format!("--gain `{name}`: no numbers in the file"));
    }
    Ok(gain)
}

/// A float64 vector from `.npy` bytes (format versions 1-3).
fn read_npy(bytes: &[u8]) -> Result<Vec<f64>, String> {
    let short = || "truncated .npy header".to_owned();
    let major = *bytes.get(6).ok_or_else(short)?;
    let (len, start) = match major {
        1 => {
            let b = bytes.get(8..10).ok_or_else(short)?;
            (u16::from_le_bytes([b[0], b[1]]) as usize, 10)
        }
        2 | 3 => {
            let b = bytes.get(8..12).ok_or_else(short)?;
            (u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as usize, 12)
        }
        v => return Err(format!("unsupported .npy version {v}")),
    };
    let header = bytes.get(start..start + len).ok_or_else(short)?;
    let header = String::from_utf8_lossy(header);
    if !header.contains("'<f8'") {
        return Err(format!(
            "the array must be float64 little-endian ('<f8'); header: {}",
            header.trim()
        ));
    }
    if header.contains("'fortran_order': True") {
        // A vector is the same either way; a matrix is refused below by its shape.
    }
    let shape = header
        .split("'shape':")
        .nth(1)
        .and_then(|r| r.split(')').next())
        .ok_or_else(|| "no shape in the .npy header".to_owned())?;
    let dims: Vec<usize> = shape
        .trim()
        .trim_start_matches('(')
        .split(',')
        .filter(|t| !t.trim().is_empty())
        .map(|t| t.trim().parse::<usize>())
        .collect::<Result<_, _>>()
        .map_err(|_| format!("bad shape `{shape})` in the .npy header"))?;
    let n = match dims[..] {
        [n] | [1, n] | [n, 1] => n,
        _ => {
            return Err(format!(
                "the gain must be a vector, not an array of shape {dims:?}"
            ));
        }
    };
    let data = &bytes[start + len..];
    if data.len() != 8 * n {
        return Err(format!("{} data bytes for {n} float64 values", data.len()));
    }
    Ok(data
        .chunks_exact(8)
        .map(|c| f64::from_le_bytes([c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7]]))
        .collect())
}

/// A `--sensor` value: `QUANTITY@POSITION` or `QUANTITY@POSITION:NOISE_STD`.
pub fn parse_sensor(text: &str) -> Result<rwiv_core::SensorParams, String> {
    let err = |why: &str| {
        format!(
            "--sensor `{text}`: {why}; expected QUANTITY@POSITION[:NOISE_STD], e.g. velocity@3 or displacement@75:0.002"
        )
    };
    let (q, rest) = text.split_once('@').ok_or_else(|| err("no `@`"))?;
    let quantity: rwiv_core::Quantity = q.parse().map_err(|e: String| err(&e))?;
    let (pos, noise) = match rest.split_once(':') {
        Some((p, n)) => (p, Some(n)),
        None => (rest, None),
    };
    let position_m: f64 = pos
        .trim()
        .parse()
        .map_err(|_| err(&format!("position `{pos}` is not a number")))?;
    let noise_std = noise
        .map(|n| {
            n.trim()
                .parse::<f64>()
                .map_err(|_| err(&format!("noise `{n}` is not a number")))
        })
        .transpose()?;
    Ok(rwiv_core::SensorParams {
        quantity,
        position_m,
        noise_std,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn init_template_parses_to_the_defaults() {
        let c = StudyConfig::from_toml(TEMPLATE, "template").unwrap();
        assert_eq!(c.params, rwiv_core::Params::default());
        assert!(c.data.aero.is_none());
    }

    #[test]
    fn npy_and_text_gains() {
        let dir = std::env::temp_dir().join(format!("rwiv-gain-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        // np.save of np.array([1.5, -2.0, 3.25])
        let mut npy = b"\x93NUMPY\x01\x00".to_vec();
        let header = "{'descr': '<f8', 'fortran_order': False, 'shape': (3,), }";
        let pad = 64 - (10 + header.len() + 1) % 64;
        let h = format!("{header}{}\n", " ".repeat(pad));
        npy.extend_from_slice(&(h.len() as u16).to_le_bytes());
        npy.extend_from_slice(h.as_bytes());
        for v in [1.5f64, -2.0, 3.25] {
            npy.extend_from_slice(&v.to_le_bytes());
        }
        let p = dir.join("k.npy");
        std::fs::write(&p, &npy).unwrap();
        assert_eq!(read_gain(&p).unwrap(), vec![1.5, -2.0, 3.25]);
        let t = dir.join("k.csv");
        std::fs::write(&t, "# gain\n1.5, -2\n3.25\n").unwrap();
        assert_eq!(read_gain(&t).unwrap(), vec![1.5, -2.0, 3.25]);
        std::fs::write(&t, "1.5, x\n").unwrap();
        assert!(read_gain(&t).unwrap_err().contains("`x` is not a number"));
        // A truncated .npy is an error, not a panic.
        for cut in [6, 8, 9, 20] {
            std::fs::write(&p, &npy[..cut]).unwrap();
            assert!(read_gain(&p).is_err(), "{cut}");
        }
        let s = parse_sensor("velocity@3").unwrap();
        assert_eq!(
            (s.quantity, s.position_m, s.noise_std),
            (rwiv_core::Quantity::Velocity, 3.0, None)
        );
        let s = parse_sensor("acceleration@75:0.02").unwrap();
        assert_eq!(s.noise_std, Some(0.02));
        assert!(
            parse_sensor("speed@3")
                .unwrap_err()
                .contains("unknown sensor quantity")
        );
        assert!(parse_sensor("velocity3").unwrap_err().contains("no `@`"));
    }
}
