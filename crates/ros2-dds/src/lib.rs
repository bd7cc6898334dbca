//! ROS 2 topics over DDS, as a ROS 2 node on rmw_cyclonedds_cpp or rmw_fastrtps_cpp sees
//! them: RTPS through `rustdds`, topics named `rt/<name>`, types `pkg::msg::dds_::Type_`,
//! payloads in CDR (`ros2-msgs`), and ROS 2's QoS profiles ([`Qos`]). No ROS installation
//! is needed.
//!
//! [`Network::Loopback`] keeps a participant on this machine: it advertises and joins
//! multicast only on 127.0.0.1 and finds its peers by unicast to 127.0.0.1's well-known
//! ports, which a Cyclone DDS participant configured with interface `lo`, multicast off
//! and peer 127.0.0.1 answers. `rustdds` has no switch that stops multicast sends
//! altogether: they go out on `lo` only. The tests run inside a network namespace that
//! holds nothing but `lo`.
//!
//! ```no_run
//! use ros2_dds::{Network, Participant, Qos};
//! use ros2_msgs::geometry_msgs::{Twist, Vector3};
//! let participant = Participant::new(0, Network::Loopback)?;
//! let cmd_vel = participant.publisher::<Twist>("/cmd_vel", Qos::DEFAULT)?;
//! let zero = Vector3 { x: 0.0, y: 0.0, z: 0.0 };
//! cmd_vel.publish(&Twist { linear: zero, angular: zero })?;
//! # Ok::<(), ros2_dds::DdsError>(())
//! ```
#![warn(missing_docs)]

mod adapter;
mod qos;

use std::marker::PhantomData;
use std::net::{IpAddr, Ipv4Addr};

use ros2_msgs::Message;
use rustdds::{DomainParticipant, DomainParticipantBuilder, TopicKind};

use adapter::CdrAdapter;
pub use qos::Qos;

/// Where a participant talks.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Network {
    /// Only this machine: locators and multicast on 127.0.0.1, unicast discovery to
    /// 127.0.0.1.
    Loopback,
    /// Every interface, multicast discovery: what a robot on a network needs.
    All,
}

/// What can go wrong on the wire.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum DdsError {
    /// The participant, a topic, a reader or a writer could not be made.
    #[error("DDS: {0}")]
    Create(String),
    /// A ROS 2 topic name that is not one.
    #[error(transparent)]
    TopicName(#[from] ros2_msgs::TopicNameError),
    /// A message could not be encoded.
    #[error(transparent)]
    Cdr(#[from] ros2_msgs::CdrError),
    /// A message could not be sent.
    #[error("DDS: cannot publish on {topic}: {reason}")]
    Write {
        /// The ROS 2 topic.
        topic: String,
        /// Why.
        reason: String,
    },
}

/// A DDS entity that could not be made.
fn create(e: impl std::fmt::Display) -> DdsError {
    DdsError::Create(e.to_string())
}

/// A DDS domain participant speaking ROS 2.
pub struct Participant {
    inner: DomainParticipant,
}

impl std::fmt::Debug for Participant {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Participant")
            .field("domain", &self.inner.domain_id())
            .finish_non_exhaustive()
    }
}

impl Participant {
    /// A participant in ROS 2 domain `domain` (`ROS_DOMAIN_ID`) on `network`.
    ///
    /// # Errors
    /// [`DdsError::Create`] when the sockets cannot be had (a domain id above 232, no
    /// free participant index).
    pub fn new(domain: u16, network: Network) -> Result<Self, DdsError> {
        let builder = DomainParticipantBuilder::new(domain);
        let builder = match network {
            Network::Loopback => builder
                .with_only_networks([IpAddr::V4(Ipv4Addr::LOCALHOST)])
                .same_host_loopback(true),
            Network::All => builder,
        };
        let inner = builder.build().map_err(create)?;
        Ok(Self { inner })
    }

    fn topic<M: Message>(&self, name: &str, qos: Qos) -> Result<rustdds::Topic, DdsError> {
        let dds_name = ros2_msgs::dds_topic_name(name)?;
        self.inner
            .create_topic(
                dds_name,
                M::dds_type_name(),
                &qos.policies(),
                TopicKind::NoKey,
            )
            .map_err(create)
    }

    /// A writer of `M` on the ROS 2 topic `name` (`/cmd_vel`).
    ///
    /// # Errors
    /// [`DdsError`] for a bad topic name or a writer that cannot be made.
    pub fn publisher<M: Message>(&self, name: &str, qos: Qos) -> Result<Publisher<M>, DdsError> {
        let topic = self.topic::<M>(name, qos)?;
        let publisher = self
            .inner
            .create_publisher(&qos.policies())
            .map_err(create)?;
        let writer = publisher
            .create_datawriter_no_key::<M, CdrAdapter<M>>(&topic, None)
            .map_err(create)?;
        Ok(Publisher {
            writer,
            topic: name.to_string(),
        })
    }

    /// A reader of `M` on the ROS 2 topic `name`.
    ///
    /// # Errors
    /// [`DdsError`] for a bad topic name or a reader that cannot be made.
    pub fn subscription<M: Message + 'static>(
        &self,
        name: &str,
        qos: Qos,
    ) -> Result<Subscription<M>, DdsError> {
        let topic = self.topic::<M>(name, qos)?;
        let subscriber = self
            .inner
            .create_subscriber(&qos.policies())
            .map_err(create)?;
        let reader = subscriber
            .create_datareader_no_key::<M, CdrAdapter<M>>(&topic, None)
            .map_err(create)?;
        Ok(Subscription {
            reader,
            broken: 0,
            _m: PhantomData,
        })
    }
}

/// Sends `M` on one topic.
pub struct Publisher<M: Message> {
    writer: rustdds::no_key::DataWriter<M, CdrAdapter<M>>,
    topic: String,
}

impl<M: Message> std::fmt::Debug for Publisher<M> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Publisher")
            .field("topic", &self.topic)
            .finish_non_exhaustive()
    }
}

impl<M: Message> Publisher<M> {
    /// Sends `message`.
    ///
    /// # Errors
    /// [`DdsError::Write`] when the writer refuses it.
    pub fn publish(&self, message: &M) -> Result<(), DdsError>
    where
        M: Clone,
    {
        self.writer
            .write(message.clone(), None)
            .map_err(|e| DdsError::Write {
                topic: self.topic.clone(),
                reason: e.to_string(),
            })
    }

    /// Waits at most `max_wait` for the reliable readers matched to acknowledge all that
    /// was sent; whether they did. A last message (a zero command before the process
    /// exits) is then on its way before the writer goes.
    pub fn flush(&self, max_wait: std::time::Duration) -> bool {
        self.writer
            .wait_for_acknowledgments(max_wait)
            .unwrap_or(false)
    }
}

/// Receives `M` from one topic.
pub struct Subscription<M: Message + 'static> {
    reader: rustdds::no_key::DataReader<M, CdrAdapter<M>>,
    broken: usize,
    _m: PhantomData<M>,
}

impl<M: Message + 'static> std::fmt::Debug for Subscription<M> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Subscription")
            .field("broken", &self.broken)
            .finish_non_exhaustive()
    }
}

impl<M: Message + 'static> Subscription<M> {
    /// Every message that arrived since the last call, oldest first, without waiting.
    /// Samples that do not decode as `M` are dropped and counted ([`Self::broken`]).
    pub fn take(&mut self) -> Vec<M> {
        let mut out = Vec::new();
        // Bounded: what is queued now, never a wait.
        for _ in 0..10_000 {
            match self.reader.take_next_sample() {
                Ok(Some(sample)) => out.push(sample.into_value()),
                Ok(None) => break,
                Err(_) => self.broken += 1,
            }
        }
        out
    }

    /// Samples that arrived but did not decode.
    pub fn broken(&self) -> usize {
        self.broken
    }
}
