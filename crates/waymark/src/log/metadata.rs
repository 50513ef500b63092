//! rosbag2's `metadata.yaml` (version 5, as ROS 2 Humble writes it), written by hand: a handful
//! of fixed keys, in a fixed order, so that the same run gives the same bytes.

use super::topics::Topic;
use std::fmt::Write as _;

/// The YAML for a bag of one file `file` whose last message is at `last_ns` (the first at 0).
pub fn yaml(topics: &[(&Topic, u64)], last_ns: u64, file: &str) -> String {
    let total: u64 = topics.iter().map(|(_, n)| n).sum();
    let mut out = String::from("rosbag2_bagfile_information:\n  version: 5\n  storage_identifier: mcap\n");
    let _ = write!(
        out,
        "  duration:\n    nanoseconds: {last_ns}\n  starting_time:\n    nanoseconds_since_epoch: 0\n  message_count: {total}\n  topics_with_message_count:\n"
    );
    for (topic, count) in topics {
        let _ = write!(
            out,
            "    - topic_metadata:\n        name: {}\n        type: {}\n        serialization_format: cdr\n        offered_qos_profiles: \"{}\"\n      message_count: {count}\n",
            topic.name,
            topic.ty,
            topic.qos().replace('\n', "\\n")
        );
    }
    let _ = write!(
        out,
        "  compression_format: \"\"\n  compression_mode: \"\"\n  relative_file_paths:\n    - {file}\n  files:\n    - path: {file}\n      starting_time:\n        nanoseconds_since_epoch: 0\n      duration:\n        nanoseconds: {last_ns}\n      message_count: {total}\n"
    );
    out
}
