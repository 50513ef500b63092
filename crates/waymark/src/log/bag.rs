//! `run --log BAG`: the run as a ROS 2 robot would have recorded it, a rosbag2 bag folder
//! (`metadata.yaml` and one `.mcap`, CDR with `ros2msg` schemas). Topics, types and frames are
//! listed in [`super::topics`] and `docs/logs.md`. Each message is logged at the stamp of the
//! reading or tick it carries (log time = header stamp: the simulator's readings arrive when
//! they are taken), in nanoseconds from the run's start.

use super::ros::{self, Header, Time};
use super::topics::{self, Topic};
use super::{frames::Frames, LogError, LogTick};
use crate::event_line::{EventBody, EventLine};
use crate::scenario::Prepared;
use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};
use waymark_core::navigator::Reading;

/// The `.mcap` file's name inside the bag folder.
pub const MCAP_NAME: &str = "waymark_0.mcap";
/// The attachment holding the scenario (as run: `--set`, `--seed` and `--estimator` applied).
pub const SCENARIO_ATTACHMENT: &str = "scenario.toml";

struct Channel {
    topic: Topic,
    id: u16,
    count: u64,
}

/// Writes one bag as the run goes.
pub struct BagWriter {
    dir: PathBuf,
    mcap: mcap::Writer<BufWriter<File>>,
    channels: Vec<Channel>,
    sequence: u32,
    last_ns: u64,
    sonar: ros::Range,
    radians_per_tick: f64,
    frames: Frames,
    /// One message's CDR bytes (reused).
    buffer: Vec<u8>,
}

fn ns(stamp_us: u64) -> u64 {
    stamp_us.saturating_mul(1000)
}

impl BagWriter {
    /// Starts the bag folder `dir` (created; a folder that holds anything but an earlier bag's
    /// files is refused) and logs what is known before the first tick: `/tf_static`, the route,
    /// the markers and the scenario.
    pub fn create(dir: &Path, prepared: &Prepared) -> Result<Self, LogError> {
        super::claim_folder(dir, &["metadata.yaml", MCAP_NAME])?;
        let io = |e: std::io::Error| LogError::Io { path: dir.join(MCAP_NAME), error: e };
        let file = File::create(dir.join(format!(".{MCAP_NAME}.partial"))).map_err(io)?;
        let options = mcap::WriteOptions::new().profile("ros2");
        let mut mcap = options.create(BufWriter::new(file)).map_err(LogError::Mcap)?;
        let s = &prepared.scenario;
        let mut channels = Vec::new();
        for topic in topics::all(prepared.sonar.angles_rad.len()) {
            let schema = ros::schema(topic.ty);
            let schema_id = mcap.add_schema(topic.ty, "ros2msg", schema.as_bytes())?;
            let metadata = BTreeMap::from([("offered_qos_profiles".to_string(), topic.qos())]);
            let id = mcap.add_channel(schema_id, &topic.name, "cdr", &metadata)?;
            channels.push(Channel { topic, id, count: 0 });
        }
        mcap.attach(&mcap::Attachment {
            log_time: 0,
            create_time: 0,
            name: SCENARIO_ATTACHMENT.into(),
            media_type: "application/toml".into(),
            data: prepared.effective_toml().into_bytes().into(),
        })?;
        let m = &prepared.sonar;
        let sonar = ros::Range {
            header: Header::default(),
            radiation_type: ros::ULTRASOUND,
            field_of_view: m.beam_width_rad as f32,
            min_range: m.min_range_m as f32,
            max_range: m.max_range_m as f32,
            range: 0.0,
        };
        let radians_per_tick = std::f64::consts::TAU / s.sensors.encoders.ticks_per_rev as f64;
        let mut bag = Self {
            dir: dir.to_path_buf(),
            mcap,
            channels,
            sequence: 0,
            last_ns: 0,
            sonar,
            radians_per_tick,
            frames: Frames::new(prepared.route.start_pose()),
            buffer: Vec::with_capacity(1024),
        };
        bag.write_static(prepared)?;
        Ok(bag)
    }

    fn write<T: serde::Serialize>(
        &mut self,
        topic: usize,
        stamp_ns: u64,
        message: &T,
    ) -> Result<(), LogError> {
        ros::encode_into(&mut self.buffer, message)?;
        let channel = &mut self.channels[topic];
        channel.count += 1;
        self.sequence = self.sequence.wrapping_add(1);
        self.last_ns = self.last_ns.max(stamp_ns);
        let header = mcap::records::MessageHeader {
            channel_id: channel.id,
            sequence: self.sequence,
            log_time: stamp_ns,
            publish_time: stamp_ns,
        };
        self.mcap.write_to_known_channel(&header, &self.buffer)?;
        Ok(())
    }

    fn write_static(&mut self, prepared: &Prepared) -> Result<(), LogError> {
        self.write(topics::TF_STATIC, 0, &super::scene::static_transforms(prepared))?;
        self.write(topics::ROUTE, 0, &super::scene::route_path(&prepared.route))?;
        self.write(topics::MARKERS, 0, &super::scene::markers(prepared))
    }

    /// One reading as the navigator received it.
    pub fn reading(&mut self, reading: &Reading) -> Result<(), LogError> {
        match *reading {
            Reading::Encoders { stamp, left_ticks, right_ticks } => {
                let t = ns(stamp);
                let message = ros::JointState {
                    header: Header::at(t, ""),
                    name: vec![topics::LEFT_WHEEL.into(), topics::RIGHT_WHEEL.into()],
                    position: vec![
                        left_ticks as f64 * self.radians_per_tick,
                        right_ticks as f64 * self.radians_per_tick,
                    ],
                    velocity: Vec::new(),
                    effort: Vec::new(),
                };
                self.write(topics::JOINT_STATES, t, &message)
            }
            Reading::Gyro { stamp, yaw_rate_radps } => {
                let t = ns(stamp);
                let mut unknown = [0.0; 9];
                unknown[0] = -1.0;
                let message = ros::Imu {
                    header: Header::at(t, topics::BASE_LINK),
                    orientation: ros::Quaternion::default(),
                    orientation_covariance: unknown,
                    angular_velocity: ros::Vector3 { x: 0.0, y: 0.0, z: yaw_rate_radps },
                    angular_velocity_covariance: [0.0; 9],
                    linear_acceleration: ros::Vector3::default(),
                    linear_acceleration_covariance: unknown,
                };
                self.write(topics::IMU, t, &message)
            }
            Reading::HallBar { stamp, pattern } => {
                self.write(topics::HALL_BAR, ns(stamp), &ros::UInt32 { data: pattern })
            }
            Reading::Range { stamp, sensor, range_m } => {
                let t = ns(stamp);
                let mut message = self.sonar.clone();
                message.header = Header::at(t, &topics::sonar_frame(sensor));
                message.range = range_m as f32;
                self.write(topics::SONAR_FIRST + sensor as usize, t, &message)
            }
        }
    }

    /// One control tick: the estimate, the truth, the command and `/tf`.
    pub fn tick(&mut self, tick: &LogTick) -> Result<(), LogError> {
        let t = ns(tick.stamp);
        self.write(topics::ESTIMATE, t, &super::scene::estimate(t, tick))?;
        self.write(topics::GROUND_TRUTH, t, &super::scene::ground_truth(t, tick))?;
        let command = ros::TwistStamped {
            header: Header::at(t, topics::BASE_LINK),
            twist: ros::Twist {
                linear: ros::Vector3 { x: tick.cmd_v_mps, y: 0.0, z: 0.0 },
                angular: ros::Vector3 { x: 0.0, y: 0.0, z: tick.cmd_omega_radps },
            },
        };
        self.write(topics::CMD_VEL, t, &command)?;
        let transforms = self.frames.tick(t, tick.estimate, tick.truth);
        self.write(topics::TF, t, &transforms)
    }

    /// One event, on `/rosout` (its `msg` is the `events.jsonl` line).
    pub fn event(&mut self, event: &EventLine) -> Result<(), LogError> {
        if matches!(
            event.event,
            EventBody::MagnetAccepted { .. } | EventBody::HeadingFixed { .. } | EventBody::Relocalised { .. }
        ) {
            self.frames.corrected();
        }
        let t = (event.t_s * 1e9).round() as u64;
        let text = crate::event_line::to_jsonl(event);
        let message = ros::Log {
            stamp: Time::from_ns(t),
            level: topics::level(&event.event),
            name: "waymark.navigator".into(),
            msg: text.trim_end().to_string(),
            file: String::new(),
            function: String::new(),
            line: 0,
        };
        self.write(topics::ROSOUT, t, &message)
    }

    /// Closes the `.mcap`, writes `metadata.yaml`, and moves both into place.
    pub fn finish(mut self) -> Result<(), LogError> {
        self.mcap.finish()?;
        let io = |path: PathBuf| move |e: std::io::Error| LogError::Io { path: path.clone(), error: e };
        let partial = self.dir.join(format!(".{MCAP_NAME}.partial"));
        std::fs::rename(&partial, self.dir.join(MCAP_NAME)).map_err(io(partial.clone()))?;
        let counts: Vec<(&Topic, u64)> = self.channels.iter().map(|c| (&c.topic, c.count)).collect();
        let yaml = super::metadata::yaml(&counts, self.last_ns, MCAP_NAME);
        let path = self.dir.join("metadata.yaml");
        std::fs::write(&path, yaml).map_err(io(path.clone()))
    }
}
