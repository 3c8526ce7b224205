//! Reading the config file and the data tables (parsed by rwiv-core's
//! [`StudyConfig`]); the commented template of `rwiv init`.

use std::path::Path;

use rwiv_core::{AeroCoefficients, AeroData, RivuletEquilibrium, StudyConfig};

/// The largest input file rwiv reads (a config, a table, a gain row): these
/// are a few kilobytes; 16 MiB holds a gain of a million entries.
pub const MAX_INPUT_BYTES: u64 = 16 << 20;

/// The bytes of the input `path` (named `what` in messages): a regular file
/// of at most `cap` bytes. A device (`/dev/zero`), a FIFO (whose open blocks
/// until a writer comes, deaf to Ctrl-C) or a folder is refused before it is
/// opened; a file that grows past the cap while being read is refused too.
pub fn read_input(what: &str, path: &Path, cap: u64) -> Result<Vec<u8>, String> {
    use std::io::Read;
    let shown = path.display();
    let meta = std::fs::metadata(path).map_err(|e| format!("cannot read {what} `{shown}`: {e}"))?;
    if !meta.is_file() {
        let kind = if meta.is_dir() {
            "a folder"
        } else {
            "a device, FIFO or socket"
        };
        return Err(format!("{what} `{shown}` is {kind}, not a regular file"));
    }
    let too_big = |n: u64| {
        format!(
            "{what} `{shown}` is {n} bytes or more; an input is at most {cap} bytes ({} MiB)",
            cap >> 20
        )
    };
    if meta.len() > cap {
        return Err(too_big(meta.len()));
    }
    let f = std::fs::File::open(path).map_err(|e| format!("cannot read {what} `{shown}`: {e}"))?;
    let mut bytes = Vec::with_capacity(meta.len() as usize);
    f.take(cap + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| format!("cannot read {what} `{shown}`: {e}"))?;
    if bytes.len() as u64 > cap {
        return Err(too_big(cap + 1));
    }
    Ok(bytes)
}

/// [`read_input`] as UTF-8 text.
pub fn read_input_text(what: &str, path: &Path, cap: u64) -> Result<String, String> {
    String::from_utf8(read_input(what, path, cap)?)
        .map_err(|_| format!("{what} `{}` is not UTF-8 text", path.display()))
}

/// Reads a config file; relative `[data]` paths are resolved against its folder.
pub fn read_config(path: &Path) -> Result<StudyConfig, String> {
    let text = read_input_text("config", path, MAX_INPUT_BYTES)?;
    let base = path.parent().unwrap_or(Path::new("."));
    StudyConfig::from_toml(&text, &path.display().to_string())
        .map(|c| c.resolve_paths(base))
        .map_err(|e| e.to_string())
}

/// The tables: the user's files where given, else the shipped surrogates.
pub fn load_data(aero: Option<&Path>, equilibrium: Option<&Path>) -> Result<AeroData, String> {
    let read = |p: &Path| read_input_text("table", p, MAX_INPUT_BYTES);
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
position_m = 3.0          # a [m] from the lower support, a node of the mesh; [1e-3 L, (1 - 1e-3) L]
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
# actuator_position_m = 3.0   # [m] from the lower support, [1e-3 L, (1 - 1e-3) L]; default: damper.position_m
design = "modal"              # the gain: "modal" (Eq. 12), "lqr" ([control.lqr]) or "given" (control.gain)
model = "full"                # designed on "full" (cable + rivulet, Eq. 11) or "cable" (the rivulet's load
                              # left out: an unknown force to the observer; robust to the rivulet model)
feedback = "state"            # "state" (every state measured) or "observer" (Kalman filter on [[control.sensor]])
# gain = [...]                # with design = "given": 4N - 2 entries, layout [u, theta, u', theta'] (or --gain FILE)
# schedule = "fixed"         # "per-wind-speed" (redesign at every U0) or "fixed"; default: fixed iff U_d is given
# design_wind_speed_mps = 9.0 # design once at U_d in [0, 100] and keep the gain fixed; default: redesign at every U0
# force_limit_n = 5000.0      # |f| <= f_max [N], [1, 1e8]; default: unlimited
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
method = "auto"           # "auto" (ROS34PW2 for the bare cable, the damper and the MR damper; DOPRI5 for active control that applies force, and for the bare cable in turbulent wind), "dopri5", "ros34pw2"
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

[semiactive]
# The MR damper of the `semiactive` case (docs/semiactive.md).
model = "bouc-wen"        # "bouc-wen" (Spencer et al. 1997) or "bingham" (friction + viscous, fitted to it)
law = "clipped-optimal"   # "passive-off", "passive-on", "clipped-optimal" (clips the [control] design's force), "clipped-viscous"
# position_m = 3.0        # [m] from the lower support; default damper.position_m
max_force_n = 8500.0      # F_max [N] at V_max and reference_velocity_mps (the force parameters are scaled to it); [1, 1e8]
reference_velocity_mps = 0.07   # [m/s], stroke velocity amplitude of F_max, at the cable's first frequency; (0, 10]
negative_stiffness_ratio = -0.3 # kappa = k a / T of "clipped-viscous"; [-0.9, 0]
power_at_max_w = 50.0     # [W], the coil's power at V_max (Yang et al. 2002: < 50 W at 200 kN); [0, 1e5]
bingham_smoothing_mps = 0.005   # v_s [m/s] of the Bingham friction f_c tanh(x'/v_s); [1e-6, 1]
switching_band = 0.01     # delta of the clipped laws' smoothed switch; [1e-4, 1]
# linearization_amplitude_m = 0.0223  # [m], stroke of the equivalent linear damper in stability/poles; default the reference stroke

[semiactive.bouc_wen]
# The laboratory damper before scaling, SI (Spencer et al. 1997, Table 1; Dyke et al. 1996, Table 1).
alpha_a = 14000.0         # [N/m]
alpha_b = 69500.0         # [N/(m V)]
c0_a = 2100.0             # [N s/m]
c0_b = 350.0              # [N s/(m V)]
c1_a = 28300.0            # [N s/m]; > 0
c1_b = 295.0              # [N s/(m V)]
k0 = 4690.0               # [N/m]
k1 = 500.0                # [N/m], the accumulator
x0 = 0.143                # [m], the accumulator's initial stroke (its preload k1 x0 is taken at installation)
gamma = 3630000.0         # [m^-n]; gamma + beta > 0
beta = 3630000.0          # [m^-n]
a = 301.0                 # A [-]
n = 2.0                   # [-]; [1, 10]
eta = 190.0               # [1/s], the command filter; (0, 1e5]
v_max = 2.25              # [V]

[turbulence]
# A turbulent wind along the cable (docs/turbulence.md): u and w at every element midpoint by the
# spectral representation method (Shinozuka and Deodatis 1991), Davenport coherence. Off while I_u = I_w = 0.
intensity_u = 0.0         # I_u = sigma_u / U0 [-]; [0, 0.5] (0: the steady wind, to the bit)
# intensity_w = 0.05      # I_w = sigma_w / U0 [-]; [0, 0.5]; default I_u / 2
spectrum = "von-karman"   # "von-karman" (ESDU 85020) or "kaimal" (EN 1991-1-4 Annex B)
length_scale_u_m = 150.0  # xL_u [m], along-wind integral length scale; (0, 10000]
length_scale_w_m = 17.5   # xL_w [m], vertical integral length scale; (0, 10000]
coherence_decay_u = 10.0  # C_u [-]: root-coherence exp(-C_u f dx / U0); [0, 100]
coherence_decay_w = 6.5   # C_w [-]; [0, 100]
cutoff_hz = 4.0           # f_c [Hz], the highest frequency generated; (0, sample_rate_hz / 2]
sample_rate_hz = 16.0     # f_s [Hz], generated samples (C1 cubic in time between them); [2 f_c, 1000]
# frequency_resolution_hz = 0.001  # df [Hz], the field repeats after 1/df >= duration; default 1 / duration_s
seed = 1                  # the realisation; the same field for a seed on any number of threads
# equilibrium_time_constant_s = 6.4  # tau [s] of theta0 following the cable-mean speed (inf: the mean U0); default 2 zeta_r / omega_r
exceedance_m = 0.05       # a [m], the statistics report the time fraction with |u_mid - u_s| > a; > 0

# Devices of the `devices` case, as many as you like, e.g.:
# [[device]]
# kind = "mr"             # the [semiactive] damper; also "viscous" (position_m, coefficient) and "active"
# position_m = 147.0      # default semiactive.position_m
# law = "passive-on"      # default semiactive.law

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
    let bytes = read_input("--gain", path, MAX_INPUT_BYTES)?;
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

/// A float64 vector from `.npy` bytes (format versions 1-3), its header
/// parsed exactly as the format defines it: a Python dict literal with the
/// keys `descr`, `fortran_order` and `shape` and nothing else. Only plain
/// float64 (`<f8`, or big-endian `>f8`) is a gain: a structured, complex,
/// datetime or object array is refused by name.
fn read_npy(bytes: &[u8]) -> Result<Vec<f64>, String> {
    let short = || "truncated .npy header".to_owned();
    if bytes.get(..6) != Some(b"\x93NUMPY".as_slice()) {
        return Err("not a .npy file (no \\x93NUMPY magic)".to_owned());
    }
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
    let header =
        std::str::from_utf8(header).map_err(|_| "the .npy header is not text".to_owned())?;
    let h = NpyHeader::parse(header)?;
    let big_endian = match h.descr.as_str() {
        "<f8" => false,
        ">f8" => true,
        d => {
            return Err(format!(
                "the array must be plain float64 ('<f8'), not {}",
                describe_dtype(d)
            ));
        }
    };
    let n = match h.shape[..] {
        [n] | [1, n] | [n, 1] => n,
        _ => {
            return Err(format!(
                "the gain must be a vector, not an array of shape {:?}",
                h.shape
            ));
        }
    };
    let data = &bytes[start + len..];
    if Some(data.len()) != n.checked_mul(8) {
        return Err(format!("{} data bytes for {n} float64 values", data.len()));
    }
    Ok(data
        .chunks_exact(8)
        .map(|c| {
            let b = [c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7]];
            if big_endian {
                f64::from_be_bytes(b)
            } else {
                f64::from_le_bytes(b)
            }
        })
        .collect())
}

/// What a numpy type string means, for the refusal.
fn describe_dtype(d: &str) -> String {
    let kind = d.trim_start_matches(['<', '>', '|', '=']).chars().next();
    let what = match kind {
        Some('c') => "a complex array",
        Some('M') | Some('m') => "a datetime or timedelta array",
        Some('O') => "an object array",
        Some('i') | Some('u') => "an integer array (save it as float64)",
        Some('f') => "a float array of another width (save it as float64)",
        Some('b') => "a boolean array",
        Some('U') | Some('S') => "a string array",
        _ => "this type",
    };
    format!("{what} (descr '{d}')")
}

/// The header dict of a `.npy` file.
#[derive(Debug)]
struct NpyHeader {
    descr: String,
    shape: Vec<usize>,
}

impl NpyHeader {
    /// `{'descr': '<f8', 'fortran_order': False, 'shape': (14,), }` and the
    /// same with any spacing; a structured `descr` (a list) is refused.
    fn parse(text: &str) -> Result<Self, String> {
        let bad = |why: &str| format!("bad .npy header ({why}): {}", text.trim());
        let mut p = Lexer {
            s: text.trim_end_matches(['\n', ' ', '\0']).trim_start(),
        };
        p.eat('{').ok_or_else(|| bad("no `{`"))?;
        let (mut descr, mut order, mut shape) = (None, None, None);
        loop {
            if p.eat('}').is_some() {
                break;
            }
            let key = p
                .string()
                .ok_or_else(|| bad("a key is not a quoted string"))?;
            p.eat(':').ok_or_else(|| bad("no `:` after a key"))?;
            match key.as_str() {
                "descr" if descr.is_none() => {
                    if p.peek() == Some('[') {
                        return Err("the array must be plain float64 ('<f8'), not a structured array (its descr is a list of fields)".to_owned());
                    }
                    descr = Some(p.string().ok_or_else(|| bad("descr is not a string"))?);
                }
                "fortran_order" if order.is_none() => {
                    order = Some(
                        p.boolean()
                            .ok_or_else(|| bad("fortran_order is not True or False"))?,
                    );
                }
                "shape" if shape.is_none() => {
                    shape = Some(
                        p.tuple()
                            .ok_or_else(|| bad("shape is not a tuple of whole numbers"))?,
                    );
                }
                k => return Err(bad(&format!("unexpected or repeated key `{k}`"))),
            }
            if p.eat(',').is_none() {
                p.eat('}')
                    .ok_or_else(|| bad("no `,` or `}` after a value"))?;
                break;
            }
        }
        if !p.s.trim().is_empty() {
            return Err(bad("text after the dict"));
        }
        match (descr, order, shape) {
            (Some(descr), Some(_), Some(shape)) => Ok(NpyHeader { descr, shape }),
            _ => Err(bad("it needs descr, fortran_order and shape")),
        }
    }
}

/// The tokens of a `.npy` header: quoted strings, True/False, int tuples.
struct Lexer<'a> {
    s: &'a str,
}

impl Lexer<'_> {
    fn skip(&mut self) {
        self.s = self.s.trim_start();
    }

    fn peek(&mut self) -> Option<char> {
        self.skip();
        self.s.chars().next()
    }

    fn eat(&mut self, c: char) -> Option<()> {
        self.skip();
        self.s = self.s.strip_prefix(c)?;
        Some(())
    }

    fn string(&mut self) -> Option<String> {
        self.skip();
        let q = self.s.chars().next().filter(|&c| c == '\'' || c == '"')?;
        let rest = &self.s[1..];
        let end = rest.find(q)?;
        let v = rest[..end].to_owned();
        self.s = &rest[end + 1..];
        Some(v)
    }

    fn boolean(&mut self) -> Option<bool> {
        self.skip();
        for (word, v) in [("True", true), ("False", false)] {
            if let Some(r) = self.s.strip_prefix(word) {
                self.s = r;
                return Some(v);
            }
        }
        None
    }

    fn tuple(&mut self) -> Option<Vec<usize>> {
        self.eat('(')?;
        let mut dims = Vec::new();
        loop {
            if self.eat(')').is_some() {
                return Some(dims);
            }
            self.skip();
            let end = self
                .s
                .find(|c: char| !c.is_ascii_digit())
                .unwrap_or(self.s.len());
            dims.push(self.s[..end].parse().ok()?);
            self.s = &self.s[end..];
            if self.eat(',').is_none() {
                self.eat(')')?;
                return Some(dims);
            }
        }
    }
}

/// A `--sensor` value: `QUANTITY@POSITION` or `QUANTITY@POSITION:NOISE_STD`.
pub fn parse_sensor(text: &str) -> Result<rwiv_core::SensorParams, String> {
    text.parse().map_err(|e| format!("--{e}"))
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

    /// The template shows every parameter: each key of each section's
    /// defaults (a `None` option is not serialised, so it may be missing)
    /// appears in that section of the template, set or commented out. The
    /// parse test above cannot see a missing key: it defaults.
    #[test]
    fn init_template_lists_every_parameter() {
        fn keys(prefix: &str, v: &toml::Value, out: &mut Vec<(String, String)>) {
            for (k, v) in v.as_table().expect("a section is a table") {
                match v {
                    toml::Value::Table(_) => keys(&format!("{prefix}.{k}"), v, out),
                    _ => out.push((prefix.to_string(), k.clone())),
                }
            }
        }
        let p = rwiv_core::Params::default();
        let sections = [
            ("cable", toml::Value::try_from(&p.cable)),
            ("wind", toml::Value::try_from(&p.wind)),
            ("rivulet", toml::Value::try_from(&p.rivulet)),
            ("damper", toml::Value::try_from(&p.damper)),
            ("control", toml::Value::try_from(&p.control)),
            ("initial", toml::Value::try_from(&p.initial)),
            ("solver", toml::Value::try_from(&p.solver)),
            ("simulation", toml::Value::try_from(&p.simulation)),
            ("semiactive", toml::Value::try_from(&p.semiactive)),
            ("turbulence", toml::Value::try_from(&p.turbulence)),
        ];
        let mut expected = Vec::new();
        for (name, v) in &sections {
            keys(name, v.as_ref().unwrap(), &mut expected);
        }
        assert!(expected.len() >= 70, "{}", expected.len());
        // The template's keys, by the section they are under.
        let mut found = std::collections::HashSet::new();
        let mut section = String::new();
        for line in TEMPLATE.lines() {
            let t = line.trim();
            // A list of tables (`[[control.sensor]]`) is shown by an example.
            let example = t.trim_start_matches('#').trim();
            if let Some(list) = example.strip_prefix("[[") {
                if let Some((s, k)) = list.trim_end_matches("]]").rsplit_once('.') {
                    found.insert((s.to_string(), k.to_string()));
                }
            } else if t.starts_with('[') {
                section = t.trim_matches(['[', ']']).to_string();
            } else if let Some((k, _)) = t.trim_start_matches('#').trim().split_once(" = ") {
                found.insert((section.clone(), k.trim().to_string()));
            }
        }
        let missing: Vec<_> = expected.iter().filter(|k| !found.contains(*k)).collect();
        assert!(missing.is_empty(), "not in the init template: {missing:?}");
    }

    /// The repository's own `rwiv.toml` is the template `rwiv init` writes.
    #[test]
    fn the_shipped_config_is_the_init_template() {
        assert!(
            include_str!("../../../rwiv.toml") == TEMPLATE,
            "rwiv.toml differs from `rwiv init`'s template: rewrite it with `rwiv init rwiv.toml --force`"
        );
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
