//! What the node says on its status topic: one word a program can match, then the detail
//! a person reads (`replanning: path blocked`).

use model::Pose;

/// The node's state, as `/diffbot/status` says it.
#[derive(Debug, Clone, PartialEq)]
pub enum Status {
    /// No goal yet, or waiting for an input (the map, odometry).
    Waiting(String),
    /// A goal was taken and a path planned to it.
    Accepted(Pose),
    /// Following the path.
    Following,
    /// A new path was taken, for this reason.
    Replanning(String),
    /// Held still or backing up: the way is blocked for now.
    Blocked(String),
    /// The goal was reached.
    Reached,
    /// The goal was given up, for this reason.
    GaveUp(String),
    /// The robot was stopped, for this reason (stale inputs, a signal).
    Stopped(String),
}

impl Status {
    /// The first word.
    pub fn word(&self) -> &'static str {
        match self {
            Status::Waiting(_) => "waiting",
            Status::Accepted(_) => "accepted",
            Status::Following => "following",
            Status::Replanning(_) => "replanning",
            Status::Blocked(_) => "blocked",
            Status::Reached => "reached",
            Status::GaveUp(_) => "gave_up",
            Status::Stopped(_) => "stopped",
        }
    }
}

impl std::fmt::Display for Status {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let word = self.word();
        match self {
            Status::Following | Status::Reached => f.write_str(word),
            Status::Accepted(g) => {
                write!(f, "{word}: goal ({:.2}, {:.2}, {:.2})", g.x, g.y, g.theta)
            }
            Status::Waiting(d)
            | Status::Replanning(d)
            | Status::Blocked(d)
            | Status::GaveUp(d)
            | Status::Stopped(d) => write!(f, "{word}: {d}"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_status_starts_with_its_word() {
        let all = [
            Status::Waiting("no map".into()),
            Status::Accepted(Pose::new(1.8, 1.0, 1.57)),
            Status::Following,
            Status::Replanning("path blocked".into()),
            Status::Blocked("held by the collision monitor".into()),
            Status::Reached,
            Status::GaveUp("no way to the goal".into()),
            Status::Stopped("odometry stale (0.62 s)".into()),
        ];
        for s in &all {
            let text = s.to_string();
            assert_eq!(text.split(':').next().unwrap(), s.word(), "{text}");
        }
        assert_eq!(all[1].to_string(), "accepted: goal (1.80, 1.00, 1.57)");
    }
}
