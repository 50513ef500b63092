//! Reading a log back: a bag folder (or its `.mcap`) of the topics in [`super::topics`], or
//! the CSV log. Bytes in, a [`Recording`] or a clean [`LogError`] out; nothing a file holds can
//! make it panic, and what it keeps is bounded by the file's size.

use super::cdr_read;
use super::csv_log::{CsvLogRow, Kind};
use super::ros::{self, JointState};
use super::{topics, LogError, LogFormat};
use std::path::{Path, PathBuf};
use waymark_core::geometry::Pose;
use waymark_core::navigator::Reading;
use waymark_core::Stamp;

/// The largest log read, bytes (a one-hour run at 100 Hz logs about 300 MB).
pub const MAX_LOG_BYTES: u64 = 4 << 30;

/// One thing the robot received, as recorded.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Recorded {
    /// A reading as the navigator takes it.
    Reading(Reading),
    /// Wheel angles (a `JointState`), rad: counts once the encoder's resolution is known.
    WheelAngles { stamp: Stamp, left_rad: f64, right_rad: f64 },
}

/// A true pose and twist (ground truth, where the log has it).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TruthSample {
    pub stamp: Stamp,
    pub pose: Pose,
    pub v_mps: f64,
    pub omega_radps: f64,
}

/// A command the robot was sent.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CommandSample {
    pub stamp: Stamp,
    pub v_mps: f64,
    pub omega_radps: f64,
}

/// What a log holds, each list in stamp order (stable: ties keep the log's order).
#[derive(Clone, Debug, PartialEq)]
pub struct Recording {
    pub format: LogFormat,
    pub received: Vec<Recorded>,
    pub commands: Vec<CommandSample>,
    pub truth: Vec<TruthSample>,
    /// The scenario attached to the log, if any.
    pub scenario: Option<String>,
}

impl Recorded {
    pub fn stamp(&self) -> Stamp {
        match *self {
            Recorded::Reading(r) => r.stamp(),
            Recorded::WheelAngles { stamp, .. } => stamp,
        }
    }
}

impl Recording {
    /// The earliest stamp in the log.
    pub fn first_stamp(&self) -> Option<Stamp> {
        let a = self.received.first().map(Recorded::stamp);
        let b = self.commands.first().map(|c| c.stamp);
        let c = self.truth.first().map(|t| t.stamp);
        [a, b, c].into_iter().flatten().min()
    }

    /// The latest stamp in the log.
    pub fn last_stamp(&self) -> Option<Stamp> {
        let a = self.received.last().map(Recorded::stamp);
        let b = self.commands.last().map(|c| c.stamp);
        let c = self.truth.last().map(|t| t.stamp);
        [a, b, c].into_iter().flatten().max()
    }

    fn sort(&mut self) {
        self.received.sort_by_key(Recorded::stamp);
        self.commands.sort_by_key(|c| c.stamp);
        self.truth.sort_by_key(|t| t.stamp);
    }
}

fn refused(path: &Path, why: &str) -> LogError {
    LogError::Refused(format!("{}: {why}", path.display()))
}

/// Reads the log at `path`: a bag folder, an `.mcap` file, or a `.csv` log.
pub fn read(path: &Path) -> Result<Recording, LogError> {
    if path.is_dir() {
        return read_mcap_file(&mcap_in(path)?);
    }
    let bytes = read_bounded(path)?;
    if bytes.starts_with(b"\x89MCAP") {
        read_mcap(&bytes, path)
    } else {
        read_csv(&bytes, path)
    }
}

/// The one `.mcap` in a bag folder.
fn mcap_in(dir: &Path) -> Result<PathBuf, LogError> {
    let io = |e: std::io::Error| LogError::Io { path: dir.to_path_buf(), error: e };
    let mut found: Vec<PathBuf> = Vec::new();
    for entry in std::fs::read_dir(dir).map_err(io)? {
        let p = entry.map_err(io)?.path();
        if p.extension().is_some_and(|e| e == "mcap") {
            found.push(p);
        }
    }
    found.sort();
    match found.len() {
        1 => Ok(found.remove(0)),
        0 => Err(refused(dir, "a bag folder holding one .mcap file (it holds none)")),
        n => Err(refused(dir, &format!("a bag folder holding one .mcap file (it holds {n})"))),
    }
}

fn read_mcap_file(path: &Path) -> Result<Recording, LogError> {
    read_mcap(&read_bounded(path)?, path)
}

fn read_bounded(path: &Path) -> Result<Vec<u8>, LogError> {
    use std::io::Read as _;
    let io = |e: std::io::Error| LogError::Io { path: path.to_path_buf(), error: e };
    let file = std::fs::File::open(path).map_err(io)?;
    let mut bytes = Vec::new();
    file.take(MAX_LOG_BYTES + 1).read_to_end(&mut bytes).map_err(io)?;
    if bytes.len() as u64 > MAX_LOG_BYTES {
        return Err(refused(path, &format!("a log of at most {} GiB", MAX_LOG_BYTES >> 30)));
    }
    Ok(bytes)
}

fn us(ns: u64) -> Stamp {
    ns / 1000
}

fn stamp_of(header: &ros::Header, log_time_ns: u64) -> Stamp {
    us(header.stamp.to_ns().unwrap_or(log_time_ns))
}

/// Reads an MCAP file's messages on the known topics; the others are skipped.
///
/// The `mcap` crate's reader can panic on a malformed file (an arithmetic overflow on a record
/// length near 2⁶⁴, found by the `log_reader` fuzz target); it runs behind a guard that turns
/// such a panic into a clean error, without printing the panic.
pub fn read_mcap(bytes: &[u8], path: &Path) -> Result<Recording, LogError> {
    quiet_panics::guard(|| read_mcap_unguarded(bytes, path))
        .unwrap_or_else(|| Err(refused(path, "a well-formed MCAP file (its reader failed on this one)")))
}

/// Runs a closure, turning its panic into `None` without the panic message on stderr.
mod quiet_panics {
    use std::cell::Cell;

    thread_local! {
        static QUIET: Cell<bool> = const { Cell::new(false) };
    }

    pub fn guard<T>(f: impl FnOnce() -> T) -> Option<T> {
        static HOOK: std::sync::Once = std::sync::Once::new();
        HOOK.call_once(|| {
            let previous = std::panic::take_hook();
            std::panic::set_hook(Box::new(move |info| {
                if !QUIET.with(Cell::get) {
                    previous(info);
                }
            }));
        });
        QUIET.with(|q| q.set(true));
        let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(f)).ok();
        QUIET.with(|q| q.set(false));
        result
    }
}

fn read_mcap_unguarded(bytes: &[u8], path: &Path) -> Result<Recording, LogError> {
    let mut rec = Recording {
        format: LogFormat::Rosbag2,
        received: Vec::new(),
        commands: Vec::new(),
        truth: Vec::new(),
        scenario: None,
    };
    for message in mcap::MessageStream::new(bytes)? {
        let m = message?;
        let (topic, t) = (m.channel.topic.as_str(), m.log_time);
        let schema = m.channel.schema.as_ref().map_or("", |s| s.name.as_str());
        let bad = |e: super::cdr_read::DecodeError| {
            refused(path, &format!("a {schema} message on {topic} at {t} ns ({e})"))
        };
        match schema {
            "sensor_msgs/msg/JointState" => {
                let js = cdr_read::joint_state(&m.data).map_err(bad)?;
                rec.received.push(wheel_angles(&js, t).ok_or_else(|| {
                    refused(
                        path,
                        &format!(
                            "a JointState on {topic} at {t} ns naming {} and {}",
                            topics::LEFT_WHEEL,
                            topics::RIGHT_WHEEL
                        ),
                    )
                })?);
            }
            "sensor_msgs/msg/Imu" => {
                let imu = cdr_read::imu(&m.data).map_err(bad)?;
                let reading =
                    Reading::Gyro { stamp: stamp_of(&imu.header, t), yaw_rate_radps: imu.angular_velocity.z };
                rec.received.push(Recorded::Reading(reading));
            }
            "std_msgs/msg/UInt32" if topic == "/hall_bar" => {
                let p = cdr_read::uint32(&m.data).map_err(bad)?;
                rec.received.push(Recorded::Reading(Reading::HallBar { stamp: us(t), pattern: p.data }));
            }
            "sensor_msgs/msg/Range" => {
                let r = cdr_read::range(&m.data).map_err(bad)?;
                let sensor = topics::sonar_index(&r.header.frame_id).or_else(|| topics::sonar_index(topic));
                let sensor = sensor
                    .ok_or_else(|| refused(path, &format!("a Range on {topic} from a sonar_NN frame")))?;
                let reading =
                    Reading::Range { stamp: stamp_of(&r.header, t), sensor, range_m: f64::from(r.range) };
                rec.received.push(Recorded::Reading(reading));
            }
            "geometry_msgs/msg/TwistStamped" if topic == "/cmd_vel" => {
                let c = cdr_read::twist_stamped(&m.data).map_err(bad)?;
                let stamp = stamp_of(&c.header, t);
                rec.commands.push(CommandSample {
                    stamp,
                    v_mps: c.twist.linear.x,
                    omega_radps: c.twist.angular.z,
                });
            }
            "nav_msgs/msg/Odometry" if topic == "/ground_truth/odom" => {
                let o = cdr_read::odometry(&m.data).map_err(bad)?;
                let p = o.pose.pose;
                let pose = Pose::new(p.position.x, p.position.y, p.orientation.to_yaw());
                let (v_mps, omega_radps) = (o.twist.twist.linear.x, o.twist.twist.angular.z);
                rec.truth.push(TruthSample { stamp: stamp_of(&o.header, t), pose, v_mps, omega_radps });
            }
            _ => {}
        }
    }
    rec.scenario = scenario_attachment(bytes)?;
    rec.sort();
    Ok(rec)
}

fn wheel_angles(js: &JointState, log_time_ns: u64) -> Option<Recorded> {
    let at = |name: &str| js.name.iter().position(|n| n == name).and_then(|i| js.position.get(i).copied());
    let (left_rad, right_rad) = match (at(topics::LEFT_WHEEL), at(topics::RIGHT_WHEEL)) {
        (Some(l), Some(r)) => (l, r),
        _ => return None,
    };
    Some(Recorded::WheelAngles { stamp: stamp_of(&js.header, log_time_ns), left_rad, right_rad })
}

fn scenario_attachment(bytes: &[u8]) -> Result<Option<String>, LogError> {
    for record in mcap::read::LinearReader::new(bytes)? {
        if let mcap::records::Record::Attachment { header, data, .. } = record? {
            if header.name == super::bag::SCENARIO_ATTACHMENT {
                return Ok(Some(String::from_utf8_lossy(&data).into_owned()));
            }
        }
    }
    Ok(None)
}

/// Reads the CSV log (`docs/logs.md`).
pub fn read_csv(bytes: &[u8], path: &Path) -> Result<Recording, LogError> {
    let mut rec = Recording {
        format: LogFormat::Csv,
        received: Vec::new(),
        commands: Vec::new(),
        truth: Vec::new(),
        scenario: None,
    };
    let mut reader = csv::Reader::from_reader(bytes);
    for (i, row) in reader.deserialize::<CsvLogRow>().enumerate() {
        let row = row.map_err(|e| refused(path, &format!("a CSV log row at line {} ({e})", i + 2)))?;
        let missing =
            |what: &str| refused(path, &format!("line {}: a {:?} row with {what}", i + 2, row.kind));
        let t = row.stamp_us;
        match row.kind {
            Kind::Encoders => {
                let (l, r) = row
                    .left_ticks
                    .zip(row.right_ticks)
                    .ok_or_else(|| missing("left_ticks and right_ticks"))?;
                rec.received.push(Recorded::Reading(Reading::Encoders {
                    stamp: t,
                    left_ticks: l,
                    right_ticks: r,
                }));
            }
            Kind::Gyro => {
                let w = row.yaw_rate_radps.ok_or_else(|| missing("yaw_rate_radps"))?;
                rec.received.push(Recorded::Reading(Reading::Gyro { stamp: t, yaw_rate_radps: w }));
            }
            Kind::HallBar => {
                let pattern = row.pattern.ok_or_else(|| missing("pattern"))?;
                rec.received.push(Recorded::Reading(Reading::HallBar { stamp: t, pattern }));
            }
            Kind::Range => {
                let (sensor, range_m) =
                    row.sensor.zip(row.range_m).ok_or_else(|| missing("sensor and range_m"))?;
                rec.received.push(Recorded::Reading(Reading::Range { stamp: t, sensor, range_m }));
            }
            Kind::CmdVel => {
                let (v, w) =
                    row.v_mps.zip(row.omega_radps).ok_or_else(|| missing("v_mps and omega_radps"))?;
                rec.commands.push(CommandSample { stamp: t, v_mps: v, omega_radps: w });
            }
            Kind::GroundTruth => {
                let xyz = row
                    .x_m
                    .zip(row.y_m)
                    .zip(row.heading_rad)
                    .ok_or_else(|| missing("x_m, y_m and heading_rad"))?;
                let ((x, y), h) = xyz;
                let pose = Pose::new(x, y, h);
                let sample = TruthSample {
                    stamp: t,
                    pose,
                    v_mps: row.v_mps.unwrap_or(0.0),
                    omega_radps: row.omega_radps.unwrap_or(0.0),
                };
                rec.truth.push(sample);
            }
        }
    }
    rec.sort();
    Ok(rec)
}
