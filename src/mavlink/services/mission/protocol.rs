//! The mission protocol's state machine (MAV_MISSION_TYPE_MISSION), pure: upload and download
//! with the vehicle's timeouts and retries, and clear. Messages in, replies and the new plan out;
//! `super::MissionService` puts it on the wire. Fence and rally types are empty and refuse
//! uploads.
//!
//! An upload is collected apart from the stored mission and replaces it only once every item
//! has arrived and passed its checks: an upload that fails or is abandoned leaves the stored
//! mission as it was.

// MISSION_REQUEST is deprecated in the XML, but the legacy protocol is still accepted.
#![allow(deprecated)]

use super::items::{ItemError, StoredMission, WireItem, e7, item_message, plan_of, task_of};
use crate::mavlink::dialect::*;
use crate::mavlink::outbox::LinkId;
use crate::time::SimTime;
use crate::vehicle::mission::Plan;
use crate::vehicle::{GeoPoint, Severity};

/// Items a mission may hold (home included), like a flight controller's storage.
pub const MAX_ITEMS: usize = 700;
/// The vehicle asks again for an item it has waited this long for, µs.
const RETRY_US: u64 = 1_000_000;
/// ... and gives the upload up after this long without an item, µs (ArduPilot: 8 s).
const UPLOAD_TIMEOUT_US: u64 = 8_000_000;

/// What the mission service wants sent. Texts are for every GCS; messages go to the peer.
#[derive(Clone, Debug, PartialEq)]
pub enum Reply {
    Message(Box<MavMessage>),
    Text(crate::vehicle::Severity, String),
}

#[derive(Clone, Debug)]
struct Upload {
    peer: (u8, u8),
    count: u16,
    items: Vec<WireItem>,
    /// When the last item arrived (or the upload began).
    last_item: SimTime,
    /// When the next item was last asked for.
    last_request: SimTime,
    /// Ask with MISSION_REQUEST (legacy clients send MISSION_ITEM).
    legacy: bool,
}

#[derive(Clone, Debug, Default)]
pub struct MissionProtocol {
    stored: StoredMission,
    upload: Option<(LinkId, Upload)>,
    /// The stored mission changed since the last `take_changed`.
    changed: bool,
}

impl MissionProtocol {
    pub fn stored(&self) -> &StoredMission {
        &self.stored
    }

    /// A persisted mission (at start-up). Returns the plan to fly, or why it is not usable.
    pub fn restore(&mut self, stored: StoredMission) -> Result<Plan, ItemError> {
        let plan = plan_of(&stored.items)?;
        self.stored = stored;
        Ok(plan)
    }

    /// Whether the stored mission changed (to persist it) since the last call.
    pub fn take_changed(&mut self) -> bool {
        std::mem::take(&mut self.changed)
    }

    /// MISSION_COUNT from `peer` on `link`.
    pub fn count(
        &mut self,
        link: LinkId,
        peer: (u8, u8),
        m: &MISSION_COUNT_DATA,
        now: SimTime,
    ) -> (Vec<Reply>, Option<Plan>) {
        if m.mission_type != MavMissionType::MAV_MISSION_TYPE_MISSION {
            let result = if m.count == 0 {
                MavMissionResult::MAV_MISSION_ACCEPTED
            } else {
                MavMissionResult::MAV_MISSION_UNSUPPORTED
            };
            return (vec![ack(peer, result, m.mission_type)], None);
        }
        if let Some((l, u)) = &self.upload
            && (*l != link || u.peer != peer)
        {
            return (
                vec![
                    Reply::Text(
                        Severity::Warning,
                        "Mission upload busy with another GCS".into(),
                    ),
                    ack(peer, MavMissionResult::MAV_MISSION_DENIED, m.mission_type),
                ],
                None,
            );
        }
        if m.count as usize > MAX_ITEMS {
            self.upload = None;
            return (
                vec![
                    Reply::Text(
                        Severity::Warning,
                        format!("Only {MAX_ITEMS} items are supported"),
                    ),
                    ack(peer, MavMissionResult::MAV_MISSION_NO_SPACE, m.mission_type),
                ],
                None,
            );
        }
        if m.count == 0 {
            self.upload = None;
            self.stored.items.clear();
            self.changed = true;
            return (
                vec![ack(
                    peer,
                    MavMissionResult::MAV_MISSION_ACCEPTED,
                    m.mission_type,
                )],
                Some(Plan::default()),
            );
        }
        let upload = Upload {
            peer,
            count: m.count,
            items: Vec::with_capacity(m.count as usize),
            last_item: now,
            last_request: now,
            legacy: false,
        };
        let request = request(&upload, 0);
        self.upload = Some((link, upload));
        (vec![request], None)
    }

    /// MISSION_ITEM_INT or (legacy) MISSION_ITEM during an upload. Returns the new plan when
    /// the last item completes it.
    pub fn item(
        &mut self,
        link: LinkId,
        peer: (u8, u8),
        seq: u16,
        item: Result<WireItem, ItemError>,
        legacy: bool,
        now: SimTime,
    ) -> (Vec<Reply>, Option<Plan>) {
        let mission = MavMissionType::MAV_MISSION_TYPE_MISSION;
        let Some((_, upload)) = self
            .upload
            .as_mut()
            .filter(|(l, u)| *l == link && u.peer == peer)
        else {
            return (
                vec![
                    Reply::Text(
                        Severity::Warning,
                        "Mission item without an upload (send MISSION_COUNT first)".into(),
                    ),
                    ack(peer, MavMissionResult::MAV_MISSION_ERROR, mission),
                ],
                None,
            );
        };
        upload.legacy = legacy;
        let expected = upload.items.len() as u16;
        if seq != expected {
            // Out of sequence: say so and ask again for the one expected (the upload goes on).
            upload.last_request = now;
            let again = request(upload, expected);
            return (
                vec![
                    ack(
                        peer,
                        MavMissionResult::MAV_MISSION_INVALID_SEQUENCE,
                        mission,
                    ),
                    again,
                ],
                None,
            );
        }
        let item = match item.and_then(|i| {
            if seq == 0 {
                Ok(i) // home: ArduPilot keeps its own
            } else {
                task_of(&i, upload.count).map(|_| i)
            }
        }) {
            Ok(i) => i,
            Err(e) => {
                self.upload = None;
                return (
                    vec![
                        Reply::Text(
                            Severity::Warning,
                            format!("Mission item {seq}: {}", e.reason),
                        ),
                        ack(peer, e.result, mission),
                    ],
                    None,
                );
            }
        };
        upload.items.push(item);
        upload.last_item = now;
        upload.last_request = now;
        if upload.items.len() < upload.count as usize {
            let next = request(upload, upload.items.len() as u16);
            return (vec![next], None);
        }
        let (_, upload) = self.upload.take().expect("an upload is in progress");
        let plan = match plan_of(&upload.items) {
            Ok(p) => p,
            Err(e) => {
                return (
                    vec![
                        Reply::Text(Severity::Warning, e.reason),
                        ack(peer, e.result, mission),
                    ],
                    None,
                );
            }
        };
        self.stored.items = upload.items;
        self.changed = true;
        (
            vec![
                Reply::Text(Severity::Info, "Flight plan received".into()),
                ack(peer, MavMissionResult::MAV_MISSION_ACCEPTED, mission),
            ],
            Some(plan),
        )
    }

    /// A MISSION_ACK from the uploading GCS that is not ACCEPTED cancels its upload.
    pub fn client_ack(&mut self, link: LinkId, peer: (u8, u8), m: &MISSION_ACK_DATA) {
        if m.mission_type == MavMissionType::MAV_MISSION_TYPE_MISSION
            && m.mavtype != MavMissionResult::MAV_MISSION_ACCEPTED
            && self
                .upload
                .as_ref()
                .is_some_and(|(l, u)| *l == link && u.peer == peer)
        {
            self.upload = None;
        }
    }

    /// MISSION_REQUEST_LIST: the count (home included).
    pub fn request_list(&self, peer: (u8, u8), mission_type: MavMissionType) -> Vec<Reply> {
        let count = if mission_type == MavMissionType::MAV_MISSION_TYPE_MISSION {
            self.stored.items.len().max(1) as u16
        } else {
            0
        };
        vec![Reply::Message(Box::new(MavMessage::MISSION_COUNT(
            MISSION_COUNT_DATA {
                count,
                target_system: peer.0,
                target_component: peer.1,
                mission_type,
                opaque_id: 0,
            },
        )))]
    }

    /// MISSION_REQUEST_INT / MISSION_REQUEST: one item (0 is home, where it is now).
    pub fn request_item(
        &self,
        peer: (u8, u8),
        seq: u16,
        mission_type: MavMissionType,
        legacy: bool,
        home: GeoPoint,
    ) -> Vec<Reply> {
        if mission_type != MavMissionType::MAV_MISSION_TYPE_MISSION {
            return vec![ack(
                peer,
                MavMissionResult::MAV_MISSION_INVALID_SEQUENCE,
                mission_type,
            )];
        }
        let item = if seq == 0 {
            WireItem {
                command: MavCmd::MAV_CMD_NAV_WAYPOINT as u16,
                frame: MavFrame::MAV_FRAME_GLOBAL as u8,
                autocontinue: 1,
                params: [0.0; 4],
                x: e7(home.lat_deg),
                y: e7(home.lon_deg),
                z: home.alt_m as f32,
            }
        } else if let Some(i) = self.stored.items.get(seq as usize) {
            *i
        } else {
            return vec![
                Reply::Text(Severity::Warning, format!("Mission: no item {seq}")),
                ack(
                    peer,
                    MavMissionResult::MAV_MISSION_INVALID_SEQUENCE,
                    mission_type,
                ),
            ];
        };
        vec![Reply::Message(Box::new(item_message(
            peer, seq, &item, legacy,
        )))]
    }

    /// MISSION_CLEAR_ALL (the caller has checked that no mission is being flown).
    pub fn clear(&mut self, peer: (u8, u8), mission_type: MavMissionType) -> (Vec<Reply>, bool) {
        if mission_type != MavMissionType::MAV_MISSION_TYPE_MISSION {
            return (
                vec![ack(
                    peer,
                    MavMissionResult::MAV_MISSION_ACCEPTED,
                    mission_type,
                )],
                false,
            );
        }
        self.upload = None;
        self.stored.items.clear();
        self.changed = true;
        (
            vec![ack(
                peer,
                MavMissionResult::MAV_MISSION_ACCEPTED,
                mission_type,
            )],
            true,
        )
    }

    /// Retries and the timeout of an upload: the link to answer and what to send.
    pub fn poll(&mut self, now: SimTime) -> Option<(LinkId, Vec<Reply>)> {
        let (link, upload) = self.upload.as_mut()?;
        let link = *link;
        if now.micros_since(upload.last_item) >= UPLOAD_TIMEOUT_US {
            let peer = upload.peer;
            self.upload = None;
            return Some((
                link,
                vec![
                    Reply::Text(Severity::Warning, "Mission upload timeout".into()),
                    ack(
                        peer,
                        MavMissionResult::MAV_MISSION_OPERATION_CANCELLED,
                        MavMissionType::MAV_MISSION_TYPE_MISSION,
                    ),
                ],
            ));
        }
        if now.micros_since(upload.last_request) >= RETRY_US {
            upload.last_request = now;
            let seq = upload.items.len() as u16;
            return Some((link, vec![request(upload, seq)]));
        }
        None
    }
}

fn ack(peer: (u8, u8), result: MavMissionResult, mission_type: MavMissionType) -> Reply {
    Reply::Message(Box::new(mission_ack(peer, result, mission_type)))
}

/// MISSION_ACK to `peer` (system, component).
pub fn mission_ack(
    peer: (u8, u8),
    result: MavMissionResult,
    mission_type: MavMissionType,
) -> MavMessage {
    MavMessage::MISSION_ACK(MISSION_ACK_DATA {
        target_system: peer.0,
        target_component: peer.1,
        mavtype: result,
        mission_type,
        opaque_id: 0,
    })
}

fn request(upload: &Upload, seq: u16) -> Reply {
    let (target_system, target_component) = upload.peer;
    let mission_type = MavMissionType::MAV_MISSION_TYPE_MISSION;
    Reply::Message(Box::new(if upload.legacy {
        MavMessage::MISSION_REQUEST(MISSION_REQUEST_DATA {
            seq,
            target_system,
            target_component,
            mission_type,
        })
    } else {
        MavMessage::MISSION_REQUEST_INT(MISSION_REQUEST_INT_DATA {
            seq,
            target_system,
            target_component,
            mission_type,
        })
    }))
}
