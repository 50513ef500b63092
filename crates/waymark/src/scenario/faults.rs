//! `[[faults]]`: hardware faults scheduled in time, ground truth that the navigator never reads
//! (like the sensors' error keys), and `[health]`: the navigator's health-check thresholds.
//! Both are documented in `docs/scenarios.md`; what each fault does is in `waymark_sim::faults`.
//!
//! ```toml
//! [[faults]]
//! kind = "gyro_bias_step"   # what goes wrong
//! start_s = 8.0             # from (default 0)
//! end_s = 12.0              # until (default: the end of the run)
//! bias_dps = 10.0           # the kind's own keys, and no others
//! ```

use serde::{Deserialize, Serialize};
use waymark_sim::faults::{Channel, FaultKind, ScheduledFault};

/// One scheduled fault as written.
#[derive(Clone, Debug, Default, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct FaultSpec {
    pub kind: FaultName,
    #[serde(default)]
    pub start_s: f64,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub end_s: Option<f64>,
    /// Sonar faults: the sensor's index (all sensors when omitted).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sensor: Option<u32>,
    /// `sonar_crosstalk`: the sensor whose echo is heard.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub from_sensor: Option<u32>,
    /// `magnet_missed`: the magnet's name in `[map]`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub magnet: Option<String>,
    /// `spurious_pattern`: the bits OR-ed into every pattern.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pattern: Option<u32>,
    /// `gyro_bias_step`, °/s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bias_dps: Option<f64>,
    /// `gyro_spike`, °/s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rate_dps: Option<f64>,
    /// `slip_burst`: each wheel's slip std meanwhile.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub slip_std: Option<f64>,
    /// `sonar_phantom`: per reading.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub probability: Option<f64>,
    /// `command_delay`, `late_readings`, s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub delay_s: Option<f64>,
    /// `late_readings`, `out_of_order`: which readings (`encoders`, `gyro`, `hall_bar`,
    /// `ultrasonic`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub readings: Option<ReadingsName>,
}

/// The kinds of fault, as named in files.
#[derive(Clone, Copy, Debug, Default, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum FaultName {
    #[default]
    EncodersFrozen,
    EncodersStale,
    SlipBurst,
    GyroBiasStep,
    GyroSpike,
    GyroStuck,
    HallBarDead,
    MagnetMissed,
    SpuriousPattern,
    SonarNan,
    SonarLost,
    SonarPhantom,
    SonarStuck,
    SonarCrosstalk,
    CommandDelay,
    LateReadings,
    OutOfOrder,
}

/// The readings a delivery fault applies to.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum ReadingsName {
    Encoders,
    Gyro,
    HallBar,
    Ultrasonic,
}

/// The keys each kind takes besides `kind`, `start_s` and `end_s`.
fn keys_of(kind: FaultName) -> &'static [&'static str] {
    use FaultName as F;
    match kind {
        F::EncodersFrozen | F::EncodersStale | F::GyroStuck | F::HallBarDead => &[],
        F::SlipBurst => &["slip_std"],
        F::GyroBiasStep => &["bias_dps"],
        F::GyroSpike => &["rate_dps"],
        F::MagnetMissed => &["magnet"],
        F::SpuriousPattern => &["pattern"],
        F::SonarNan | F::SonarLost | F::SonarStuck => &["sensor?"],
        F::SonarPhantom => &["sensor?", "probability"],
        F::SonarCrosstalk => &["sensor", "from_sensor"],
        F::CommandDelay => &["delay_s"],
        F::LateReadings => &["readings", "delay_s"],
        F::OutOfOrder => &["readings"],
    }
}

impl FaultName {
    /// The name as written in files.
    pub fn name(self) -> String {
        toml::Value::try_from(self).ok().and_then(|v| v.as_str().map(str::to_owned)).unwrap_or_default()
    }
}

/// The keys of a kind as a message lists them.
fn listed(keys: &[&str]) -> String {
    if keys.is_empty() {
        return "no other keys".into();
    }
    keys.iter()
        .map(|k| match k.strip_suffix('?') {
            Some(optional) => format!("`{optional}` (optional)"),
            None => format!("`{k}`"),
        })
        .collect::<Vec<_>>()
        .join(", ")
}

impl FaultSpec {
    fn given(&self) -> [(&'static str, bool); 10] {
        [
            ("sensor", self.sensor.is_some()),
            ("from_sensor", self.from_sensor.is_some()),
            ("magnet", self.magnet.is_some()),
            ("pattern", self.pattern.is_some()),
            ("bias_dps", self.bias_dps.is_some()),
            ("rate_dps", self.rate_dps.is_some()),
            ("slip_std", self.slip_std.is_some()),
            ("probability", self.probability.is_some()),
            ("delay_s", self.delay_s.is_some()),
            ("readings", self.readings.is_some()),
        ]
    }
}

type Check = Result<(), (String, String)>;

/// Longest delay a fault may add, s: longer is a sensor lost, which the stale faults model.
pub const MAX_FAULT_DELAY_S: f64 = 10.0;
/// Latest a fault may start or end, s (about four months: beyond any run's `max_time_s` at
/// the bounds' 10⁹ ticks of 10 ms).
pub const MAX_FAULT_TIME_S: f64 = 1e7;

/// Most `[[faults]]` entries: each is looked at once a tick.
pub const MAX_FAULTS: usize = 1000;

/// Checks every `[[faults]]` entry: its window, the keys its kind takes, their ranges.
pub fn validate(faults: &[FaultSpec], magnets: &[String], sonars: u32) -> Check {
    if faults.len() > MAX_FAULTS {
        return Err(("faults".into(), format!("at most {MAX_FAULTS} faults, found {}", faults.len())));
    }
    for (i, f) in faults.iter().enumerate() {
        let key = |k: &str| format!("faults[{i}].{k}");
        let kind = f.kind;
        let wanted = keys_of(kind);
        for (name, given) in f.given() {
            let optional = wanted.contains(&format!("{name}?").as_str());
            let required = wanted.contains(&name);
            if given && !(required || optional) {
                let expected =
                    format!("no `{name}` for kind \"{}\" (it takes {})", kind.name(), listed(wanted));
                return Err((key(name), expected));
            }
            if !given && required {
                return Err((key("kind"), format!("the key `{name}` with kind \"{}\"", kind.name())));
            }
        }
        if !(0.0..=MAX_FAULT_TIME_S).contains(&f.start_s) {
            return Err((
                key("start_s"),
                format!("a time from 0 to {MAX_FAULT_TIME_S:e} s, found {}", f.start_s),
            ));
        }
        if let Some(end) = f.end_s.filter(|end| !(*end > f.start_s && *end <= MAX_FAULT_TIME_S)) {
            return Err((
                key("end_s"),
                format!("a time > start_s = {} and at most {MAX_FAULT_TIME_S:e} s, found {end}", f.start_s),
            ));
        }
        for (name, v) in [("sensor", f.sensor), ("from_sensor", f.from_sensor)] {
            if let Some(s) = v.filter(|s| *s >= sonars) {
                return Err((
                    key(name),
                    format!("a sensor index below the {sonars} of [sensors.ultrasonic], found {s}"),
                ));
            }
        }
        if let Some(name) = f.magnet.as_ref().filter(|m| !magnets.contains(m)) {
            return Err((key("magnet"), format!("the name of a magnet in [map], found `{name}`")));
        }
        if let Some(p) = f.probability.filter(|p| !(0.0..=1.0).contains(p)) {
            return Err((key("probability"), format!("a probability in [0, 1], found {p}")));
        }
        if let Some(s) = f.slip_std.filter(|s| !(0.0..=0.5).contains(s)) {
            return Err((key("slip_std"), format!("a slip std in [0, 0.5], found {s}")));
        }
        if let Some(d) = f.delay_s.filter(|d| !(*d > 0.0 && *d <= MAX_FAULT_DELAY_S)) {
            return Err((key("delay_s"), format!("a delay in (0, {MAX_FAULT_DELAY_S}] s, found {d}")));
        }
        for (name, v) in [("bias_dps", f.bias_dps), ("rate_dps", f.rate_dps)] {
            if let Some(v) = v.filter(|v| !v.is_finite() || v.abs() > 1e6) {
                return Err((key(name), format!("a rate of at most 1e6 °/s in magnitude, found {v}")));
            }
        }
    }
    Ok(())
}

fn micros(s: f64) -> u64 {
    (s * 1e6).round() as u64
}

/// The simulator's schedule of the faults (validated first).
pub fn build(faults: &[FaultSpec], magnets: &[String]) -> Vec<ScheduledFault> {
    faults
        .iter()
        .map(|f| {
            let sensor = f.sensor.map(|s| s as u8);
            let channel = match f.readings.unwrap_or(ReadingsName::Encoders) {
                ReadingsName::Encoders => Channel::Encoders,
                ReadingsName::Gyro => Channel::Gyro,
                ReadingsName::HallBar => Channel::HallBar,
                ReadingsName::Ultrasonic => Channel::Ultrasonic,
            };
            let delay_us = micros(f.delay_s.unwrap_or(0.0));
            let kind = match f.kind {
                FaultName::EncodersFrozen => FaultKind::EncodersFrozen,
                FaultName::EncodersStale => FaultKind::EncodersStale,
                FaultName::SlipBurst => FaultKind::SlipBurst { slip_std: f.slip_std.unwrap_or(0.0) },
                FaultName::GyroBiasStep => {
                    FaultKind::GyroBiasStep { bias_radps: f.bias_dps.unwrap_or(0.0).to_radians() }
                }
                FaultName::GyroSpike => {
                    FaultKind::GyroSpike { rate_radps: f.rate_dps.unwrap_or(0.0).to_radians() }
                }
                FaultName::GyroStuck => FaultKind::GyroStuck,
                FaultName::HallBarDead => FaultKind::HallBarDead,
                FaultName::MagnetMissed => FaultKind::MagnetMissed {
                    magnet: magnets.iter().position(|m| Some(m) == f.magnet.as_ref()).unwrap_or(usize::MAX),
                },
                FaultName::SpuriousPattern => FaultKind::SpuriousPattern { pattern: f.pattern.unwrap_or(0) },
                FaultName::SonarNan => FaultKind::SonarNan { sensor },
                FaultName::SonarLost => FaultKind::SonarLost { sensor },
                FaultName::SonarPhantom => {
                    FaultKind::SonarPhantom { sensor, probability: f.probability.unwrap_or(0.0) }
                }
                FaultName::SonarStuck => FaultKind::SonarStuck { sensor },
                FaultName::SonarCrosstalk => FaultKind::SonarCrosstalk {
                    sensor: sensor.unwrap_or(0),
                    from: f.from_sensor.unwrap_or(0) as u8,
                },
                FaultName::CommandDelay => FaultKind::CommandDelay { delay_us },
                FaultName::LateReadings => FaultKind::LateReadings { channel, delay_us },
                FaultName::OutOfOrder => FaultKind::OutOfOrder { channel },
            };
            ScheduledFault { kind, start_us: micros(f.start_s), end_us: f.end_s.map_or(u64::MAX, micros) }
        })
        .collect()
}
