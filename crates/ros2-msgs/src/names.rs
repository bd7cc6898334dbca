//! The names ROS 2 gives its types and topics on DDS.

/// `pkg::msg::dds_::Type_` for the ROS 2 type `pkg/msg/Type`, as rmw implementations
/// register it.
pub fn dds_type_name(ros_name: &str) -> String {
    let (namespace, ty) = ros_name.rsplit_once('/').unwrap_or(("", ros_name));
    let mut out = namespace.replace('/', "::");
    if !out.is_empty() {
        out.push_str("::");
    }
    out.push_str("dds_::");
    out.push_str(ty);
    out.push('_');
    out
}

/// Why a string is not a ROS 2 topic name diffbot can map to DDS.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{name:?} is not a ROS 2 topic name: {why}")]
pub struct TopicNameError {
    /// The name given.
    pub name: String,
    /// What is wrong with it.
    pub why: &'static str,
}

/// The DDS topic of a ROS 2 topic: `rt/odom` for `/odom`. A relative name is taken in
/// the root namespace (`odom` is `/odom`); private names (`~`) and substitutions need a
/// node and are refused.
///
/// # Errors
/// [`TopicNameError`] unless every token is letters, digits and `_`, not starting with
/// a digit, separated by single `/`.
pub fn dds_topic_name(ros_name: &str) -> Result<String, TopicNameError> {
    let fail = |why| TopicNameError {
        name: ros_name.to_string(),
        why,
    };
    let relative = ros_name.strip_prefix('/').unwrap_or(ros_name);
    if relative.is_empty() {
        return Err(fail("it names no topic"));
    }
    for token in relative.split('/') {
        let Some(first) = token.chars().next() else {
            return Err(fail("it has an empty token (`//` or a trailing `/`)"));
        };
        if first.is_ascii_digit() {
            return Err(fail("a token starts with a digit"));
        }
        if !token.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') {
            return Err(fail("only letters, digits, `_` and `/` are allowed"));
        }
    }
    Ok(format!("rt/{relative}"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn type_names_follow_rmw() {
        assert_eq!(
            dds_type_name("nav_msgs/msg/Odometry"),
            "nav_msgs::msg::dds_::Odometry_"
        );
        assert_eq!(
            dds_type_name("tf2_msgs/msg/TFMessage"),
            "tf2_msgs::msg::dds_::TFMessage_"
        );
    }

    #[test]
    fn topics_get_the_rt_prefix() {
        assert_eq!(dds_topic_name("/odom").unwrap(), "rt/odom");
        assert_eq!(dds_topic_name("scan").unwrap(), "rt/scan");
        assert_eq!(
            dds_topic_name("/robot1/cmd_vel").unwrap(),
            "rt/robot1/cmd_vel"
        );
        for bad in [
            "", "/", "//odom", "/odom/", "/1odom", "~/odom", "/od om", "/{node}",
        ] {
            assert!(dds_topic_name(bad).is_err(), "{bad:?}");
        }
    }
}
