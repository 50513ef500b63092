//! How readings and commands travel between the simulated hardware and the navigator when the
//! scenario's delivery faults say so (`waymark_sim::faults`): readings late or out of order,
//! wheel commands delayed. Without such faults everything passes straight through, in the
//! order the sensors were read.

use std::collections::VecDeque;
use waymark_core::kinematics::WheelSpeeds;
use waymark_core::navigator::Reading;
use waymark_core::Stamp;
use waymark_sim::faults::{Channel, Delivery};

/// Readings on their way to the navigator.
#[derive(Debug, Default)]
pub struct Deliveries {
    /// Late readings: when each is due, in the order they were taken.
    late: Vec<(Stamp, Reading)>,
    /// A reading held back until the next one of its channel has gone (out of order).
    held: [Option<Reading>; 4],
    ready: Vec<Reading>,
}

impl Deliveries {
    /// The late readings due at `now` come first, in the order they were taken.
    pub fn start_tick(&mut self, now: Stamp) {
        self.ready.clear();
        let ready = &mut self.ready;
        self.late.retain(|&(due, reading)| {
            let go = due <= now;
            if go {
                ready.push(reading);
            }
            !go
        });
    }

    /// One reading taken now, delivered as `how` says.
    pub fn offer(&mut self, now: Stamp, channel: Channel, reading: Reading, how: Delivery) {
        match how {
            Delivery::Now => {
                self.ready.push(reading);
                if let Some(held) = self.held[channel as usize].take() {
                    self.ready.push(held);
                }
            }
            Delivery::Late(delay_us) => self.late.push((now.saturating_add(delay_us), reading)),
            Delivery::AfterNext => {
                if let Some(previous) = self.held[channel as usize].replace(reading) {
                    self.ready.push(previous);
                }
            }
        }
    }

    /// The readings to hand over this tick, in order.
    pub fn ready(&self) -> &[Reading] {
        &self.ready
    }
}

/// Wheel commands on their way to the motors.
#[derive(Debug, Default)]
pub struct Commands {
    sent: VecDeque<(Stamp, WheelSpeeds)>,
    applied: WheelSpeeds,
}

impl Commands {
    /// The command sent at `now`; returns the one the motors act on, sent `delay_us` before
    /// (standing still before the first such).
    pub fn send(&mut self, now: Stamp, command: WheelSpeeds, delay_us: u64) -> WheelSpeeds {
        if delay_us == 0 && self.sent.is_empty() {
            self.applied = command;
            return command;
        }
        self.sent.push_back((now, command));
        while let Some(&(sent_at, c)) = self.sent.front() {
            if sent_at.saturating_add(delay_us) > now {
                break;
            }
            self.applied = c;
            self.sent.pop_front();
        }
        self.applied
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn gyro(stamp: Stamp) -> Reading {
        Reading::Gyro { stamp, yaw_rate_radps: 0.0 }
    }

    #[test]
    fn a_held_reading_goes_after_its_successor_and_a_late_one_when_due() {
        let mut d = Deliveries::default();
        d.start_tick(0);
        d.offer(0, Channel::Gyro, gyro(0), Delivery::AfterNext);
        assert!(d.ready().is_empty());
        d.start_tick(10);
        d.offer(10, Channel::Gyro, gyro(10), Delivery::Now);
        assert_eq!(d.ready(), [gyro(10), gyro(0)]);
        d.start_tick(20);
        d.offer(20, Channel::Gyro, gyro(20), Delivery::Late(15));
        assert!(d.ready().is_empty());
        d.start_tick(30);
        assert!(d.ready().is_empty(), "due at 35");
        d.start_tick(40);
        assert_eq!(d.ready(), [gyro(20)]);
    }

    #[test]
    fn commands_reach_the_motors_after_their_delay() {
        let mut c = Commands::default();
        let w = |v: f64| WheelSpeeds { left_mps: v, right_mps: v };
        assert_eq!(c.send(0, w(0.1), 20), w(0.0));
        assert_eq!(c.send(10, w(0.2), 20), w(0.0));
        assert_eq!(c.send(20, w(0.3), 20), w(0.1));
        assert_eq!(c.send(30, w(0.4), 20), w(0.2));
        let mut c = Commands::default();
        assert_eq!(c.send(0, w(0.5), 0), w(0.5), "no delay: straight through");
    }
}
