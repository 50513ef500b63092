//! Decoding the messages `replay` reads from CDR bytes, with every length checked against the
//! bytes left before anything is allocated. (The `cdr` crate allocates a string's claimed
//! length, up to 4 GiB, before reading it: the `log_reader` fuzz target found a 70 kB file that
//! took 2 GB. Writing still goes through `cdr`.)
//!
//! XCDR1 as ROS 2 writes it: a 4-byte encapsulation header (byte 1: 0 big-endian, 1
//! little-endian), then each primitive aligned to its size from the start of the payload;
//! strings are a u32 length (with the terminating NUL), the bytes and the NUL; sequences a u32
//! count and their elements.

use super::ros::{
    Covariance6, Header, Imu, JointState, Odometry, Pose, PoseWithCovariance, Quaternion, Range, Time, Twist,
    TwistStamped, TwistWithCovariance, UInt32, Vector3,
};

/// Why bytes are not the message.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{0}")]
pub struct DecodeError(pub String);

type Result<T> = std::result::Result<T, DecodeError>;

struct Cursor<'a> {
    payload: &'a [u8],
    pos: usize,
    little: bool,
}

impl<'a> Cursor<'a> {
    fn new(bytes: &'a [u8]) -> Result<Self> {
        match bytes {
            [0, kind, _, _, payload @ ..] if *kind <= 1 => Ok(Self { payload, pos: 0, little: *kind == 1 }),
            _ => Err(DecodeError("a CDR encapsulation header (00 00 or 00 01)".into())),
        }
    }

    fn bytes(&mut self, n: usize) -> Result<&'a [u8]> {
        let end = self.pos.checked_add(n).filter(|&e| e <= self.payload.len());
        let end = end.ok_or_else(|| {
            DecodeError(format!("{n} more bytes at offset {} (the message ends)", self.pos))
        })?;
        let out = &self.payload[self.pos..end];
        self.pos = end;
        Ok(out)
    }

    fn align(&mut self, n: usize) -> Result<()> {
        let pad = (n - self.pos % n) % n;
        self.bytes(pad).map(|_| ())
    }

    fn array<const N: usize>(&mut self) -> Result<[u8; N]> {
        self.align(N)?;
        let mut out = [0u8; N];
        out.copy_from_slice(self.bytes(N)?);
        if !self.little {
            out.reverse();
        }
        Ok(out)
    }

    fn u8(&mut self) -> Result<u8> {
        Ok(self.bytes(1)?[0])
    }
    fn u32(&mut self) -> Result<u32> {
        self.array::<4>().map(u32::from_le_bytes)
    }
    fn i32(&mut self) -> Result<i32> {
        self.array::<4>().map(i32::from_le_bytes)
    }
    fn f32(&mut self) -> Result<f32> {
        self.array::<4>().map(f32::from_le_bytes)
    }
    fn f64(&mut self) -> Result<f64> {
        self.array::<8>().map(f64::from_le_bytes)
    }

    /// A sequence's count, refused if its elements (each at least `min_size` bytes) could not
    /// fit in what is left.
    fn count(&mut self, min_size: usize) -> Result<usize> {
        let n = self.u32()? as usize;
        let left = self.payload.len() - self.pos;
        if n.saturating_mul(min_size.max(1)) > left {
            return Err(DecodeError(format!("a sequence of {n} that fits in the {left} bytes left")));
        }
        Ok(n)
    }

    fn string(&mut self) -> Result<String> {
        let n = self.count(1)?;
        let raw = self.bytes(n)?;
        let text = raw.strip_suffix(&[0]).unwrap_or(raw);
        Ok(String::from_utf8_lossy(text).into_owned())
    }

    fn f64s(&mut self) -> Result<Vec<f64>> {
        let n = self.count(8)?;
        (0..n).map(|_| self.f64()).collect()
    }

    fn time(&mut self) -> Result<Time> {
        Ok(Time { sec: self.i32()?, nanosec: self.u32()? })
    }

    fn header(&mut self) -> Result<Header> {
        Ok(Header { stamp: self.time()?, frame_id: self.string()? })
    }

    fn vector3(&mut self) -> Result<Vector3> {
        Ok(Vector3 { x: self.f64()?, y: self.f64()?, z: self.f64()? })
    }

    fn quaternion(&mut self) -> Result<Quaternion> {
        Ok(Quaternion { x: self.f64()?, y: self.f64()?, z: self.f64()?, w: self.f64()? })
    }

    fn nine(&mut self) -> Result<[f64; 9]> {
        let mut out = [0.0; 9];
        for x in &mut out {
            *x = self.f64()?;
        }
        Ok(out)
    }

    fn covariance(&mut self) -> Result<Covariance6> {
        let mut out = [0.0; 36];
        for x in &mut out {
            *x = self.f64()?;
        }
        Ok(Covariance6(out))
    }

    fn twist(&mut self) -> Result<Twist> {
        Ok(Twist { linear: self.vector3()?, angular: self.vector3()? })
    }
}

/// `sensor_msgs/JointState`.
pub fn joint_state(bytes: &[u8]) -> Result<JointState> {
    let mut c = Cursor::new(bytes)?;
    let header = c.header()?;
    let n = c.count(4)?;
    let name = (0..n).map(|_| c.string()).collect::<Result<Vec<_>>>()?;
    Ok(JointState { header, name, position: c.f64s()?, velocity: c.f64s()?, effort: c.f64s()? })
}

/// `sensor_msgs/Imu`.
pub fn imu(bytes: &[u8]) -> Result<Imu> {
    let mut c = Cursor::new(bytes)?;
    Ok(Imu {
        header: c.header()?,
        orientation: c.quaternion()?,
        orientation_covariance: c.nine()?,
        angular_velocity: c.vector3()?,
        angular_velocity_covariance: c.nine()?,
        linear_acceleration: c.vector3()?,
        linear_acceleration_covariance: c.nine()?,
    })
}

/// `sensor_msgs/Range`.
pub fn range(bytes: &[u8]) -> Result<Range> {
    let mut c = Cursor::new(bytes)?;
    Ok(Range {
        header: c.header()?,
        radiation_type: c.u8()?,
        field_of_view: c.f32()?,
        min_range: c.f32()?,
        max_range: c.f32()?,
        range: c.f32()?,
    })
}

/// `std_msgs/UInt32`.
pub fn uint32(bytes: &[u8]) -> Result<UInt32> {
    Ok(UInt32 { data: Cursor::new(bytes)?.u32()? })
}

/// `geometry_msgs/TwistStamped`.
pub fn twist_stamped(bytes: &[u8]) -> Result<TwistStamped> {
    let mut c = Cursor::new(bytes)?;
    Ok(TwistStamped { header: c.header()?, twist: c.twist()? })
}

/// `nav_msgs/Odometry`.
pub fn odometry(bytes: &[u8]) -> Result<Odometry> {
    let mut c = Cursor::new(bytes)?;
    let header = c.header()?;
    let child_frame_id = c.string()?;
    let pose = Pose { position: c.vector3()?, orientation: c.quaternion()? };
    let pose = PoseWithCovariance { pose, covariance: c.covariance()? };
    let twist = TwistWithCovariance { twist: c.twist()?, covariance: c.covariance()? };
    Ok(Odometry { header, child_frame_id, pose, twist })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::log::ros::{encode, Vector3};

    fn header(frame: &str) -> Header {
        Header { stamp: Time { sec: 3, nanosec: 7 }, frame_id: frame.into() }
    }

    #[test]
    fn reads_back_what_the_cdr_crate_wrote() {
        let js = JointState {
            header: header("a"),
            name: vec!["left_wheel_joint".into(), "right_wheel_joint".into()],
            position: vec![1.5, -2.25],
            velocity: vec![],
            effort: vec![0.5],
        };
        assert_eq!(joint_state(&encode(&js).unwrap()).unwrap(), js);
        let r = Range {
            header: header("sonar_03"),
            radiation_type: 0,
            field_of_view: 0.4,
            min_range: 0.02,
            max_range: 4.0,
            range: f32::INFINITY,
        };
        assert_eq!(range(&encode(&r).unwrap()).unwrap(), r);
        let t = TwistStamped {
            header: header("base_link"),
            twist: Twist {
                linear: Vector3 { x: 0.2, y: 0.0, z: 0.0 },
                angular: Vector3 { x: 0.0, y: 0.0, z: -0.1 },
            },
        };
        assert_eq!(twist_stamped(&encode(&t).unwrap()).unwrap(), t);
        let o =
            Odometry { header: header("map"), child_frame_id: "ground_truth".into(), ..Odometry::default() };
        assert_eq!(odometry(&encode(&o).unwrap()).unwrap(), o);
        let i = Imu { header: header(""), orientation_covariance: [-1.0; 9], ..Imu::default() };
        assert_eq!(imu(&encode(&i).unwrap()).unwrap(), i);
        assert_eq!(uint32(&encode(&UInt32 { data: 0xF0 }).unwrap()).unwrap(), UInt32 { data: 0xF0 });
    }

    #[test]
    fn big_endian_by_hand_and_lengths_checked_before_allocating() {
        // Big-endian UInt32 7.
        assert_eq!(uint32(&[0, 0, 0, 0, 0, 0, 0, 7]).unwrap().data, 7);
        // A string claiming 4 GiB in a 12-byte message is refused, not allocated.
        let claim = [0, 1, 0, 0, 1, 0, 0, 0, 2, 0, 0, 0, 0xFF, 0xFF, 0xFF, 0xFF];
        assert!(twist_stamped(&claim).is_err());
        assert!(imu(&[1, 2]).is_err());
        assert!(joint_state(&[]).is_err());
    }
}
