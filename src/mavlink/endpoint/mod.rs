//! The sans-IO vehicle endpoint: the links `link` tells it of, the microservices
//! (`super::services`), each frame routed to the one it is for (`routing`), and what they
//! queue sent as frames (`wire`). Time comes in as an argument; bytes go out through
//! `take_outgoing`. Every command addressed to us gets exactly one COMMAND_ACK.

use crate::mavlink::identity::AUTOPILOT_COMPONENT;
use crate::mavlink::outbox::{LinkId, Outbox};
use crate::mavlink::services::announcements::Announcements;
use crate::mavlink::services::camera::{
    CAMERA_COMPONENT, CameraRequest, CameraService, CameraSetup, PhotoResult, Storage,
};
use crate::mavlink::services::command::autopilot::AutopilotCommands;
use crate::mavlink::services::logs::{LogService, LogStore};
use crate::mavlink::services::mission::MissionService;
use crate::mavlink::services::params;
use crate::mavlink::services::signing::{DropCounts, LinkInfo, SigningService};
use crate::mavlink::services::sticks::SticksService;
use crate::mavlink::services::streams::StreamService;
use crate::sim::{SimTime, SimVehicle};

mod routing;
mod wire;

pub use wire::Outgoing;
use wire::{Links, Wire};

pub struct MavlinkVehicle {
    links: Links,
    wire: Wire,
    commands: AutopilotCommands,
    streams: StreamService,
    missions: MissionService,
    sticks: SticksService,
    signing: SigningService,
    announcements: Announcements,
    logs: LogService,
    /// The camera component (100), once `set_camera` gave it its streams.
    camera: Option<CameraService>,
}

impl MavlinkVehicle {
    /// `unix_epoch_us`: the wall clock's Unix time at simulated time zero, µs (SYSTEM_TIME).
    pub fn new(unix_epoch_us: u64) -> Self {
        Self {
            links: Links::new(),
            wire: Wire::default(),
            commands: AutopilotCommands::default(),
            streams: StreamService::new(unix_epoch_us),
            missions: MissionService::default(),
            sticks: SticksService,
            signing: SigningService::default(),
            announcements: Announcements::default(),
            logs: LogService::default(),
            camera: None,
        }
    }

    /// Telemetry that is due and the autopilot's events, to every link.
    pub fn poll(&mut self, v: &mut SimVehicle) {
        let mut out = Outbox::new(v.autopilot().sysid(), AUTOPILOT_COMPONENT);
        self.sticks.poll(v, &mut out);
        self.announcements.autopilot_events(v, &mut out);
        params::announce_changes(v, &mut out);
        self.announcements.state_changes(v, &mut out);
        self.missions.poll(v, &mut out);
        self.streams.poll(self.links.keys().copied(), v, &mut out);
        if let Some(camera) = self.camera.as_mut() {
            let mut from_camera = out.with_component(CAMERA_COMPONENT);
            camera.poll(v, self.streams.scale(), &mut from_camera);
            out.append(from_camera);
        }
        self.send(out);
    }

    /// The camera component (100) with `setup`'s streams: its HEARTBEAT on every link from the
    /// next `poll`, its protocol answered (`services::camera`).
    pub fn set_camera(&mut self, setup: CameraSetup) {
        let epoch = self.streams.unix_epoch_us();
        self.camera = Some(CameraService::new(setup, epoch));
    }

    /// What the camera asks of the I/O edge (photos to render and write, video to record).
    pub fn take_camera_requests(&mut self) -> Vec<CameraRequest> {
        self.camera
            .as_mut()
            .map(CameraService::take_requests)
            .unwrap_or_default()
    }

    /// The edge wrote photo `index` (its file:// URL) or could not (why).
    pub fn photo_done(&mut self, index: u32, result: PhotoResult, sysid: u8) {
        let mut out = Outbox::new(sysid, CAMERA_COMPONENT);
        if let Some(camera) = self.camera.as_mut() {
            camera.photo_done(index, result, &mut out);
        }
        self.send(out);
    }

    /// The photos folder's filesystem as the edge measured it (None: none usable).
    pub fn set_camera_storage(&mut self, storage: Option<Storage>) {
        if let Some(camera) = self.camera.as_mut() {
            camera.set_storage(storage);
        }
    }

    /// The video capture sink refused a start or stop: the GCS hears why.
    pub fn video_capture_failed(&mut self, why: &str, sysid: u8) {
        let mut out = Outbox::new(sysid, CAMERA_COMPONENT);
        if let Some(camera) = self.camera.as_mut() {
            camera.video_capture_failed(why, &mut out);
        }
        self.send(out);
    }

    /// The log protocol's requests since the last call and what it has due, answered from
    /// `store` (the edge's logs). Call it every turn, after `poll`.
    pub fn serve_logs(&mut self, store: &mut dyn LogStore, v: &SimVehicle) {
        let mut out = Outbox::new(v.autopilot().sysid(), AUTOPILOT_COMPONENT);
        self.logs
            .serve(store, v.autopilot().is_armed(), v.time(), &mut out);
        self.send(out);
    }

    /// Whether a log listing or transfer is under way.
    pub fn log_transfer_busy(&self) -> bool {
        self.logs.busy()
    }

    /// The stored mission as its items are on the wire (home first): what the DataFlash log
    /// lists as CMD rows.
    pub fn mission_items(&self) -> &[crate::mavlink::WireItem] {
        self.missions.items()
    }

    pub fn take_outgoing(&mut self) -> Vec<Outgoing> {
        self.wire.take()
    }

    /// A new peer (a TCP client, a UDP peer heard from, or a configured --out target).
    pub fn add_link(&mut self, link: LinkId) {
        self.links.entry(link).or_default();
    }

    /// A new peer, with what the I/O layer knows of it.
    pub fn add_link_with(&mut self, link: LinkId, info: LinkInfo) {
        self.links.entry(link).or_default().info = info;
    }

    pub fn remove_link(&mut self, link: LinkId) {
        self.links.remove(&link);
        self.streams.forget(link);
    }

    pub fn links(&self) -> impl Iterator<Item = LinkId> + '_ {
        self.links.keys().copied()
    }

    /// When `link` was last heard from.
    pub fn last_heard(&self, link: LinkId) -> Option<SimTime> {
        self.links.get(&link).and_then(|l| l.last_heard)
    }

    /// How fast simulated time runs against the wall clock (telemetry's rates; see
    /// `StreamService::set_wall_speedup`).
    pub fn set_wall_speedup(&mut self, speedup: f64) {
        self.streams.set_wall_speedup(speedup);
    }

    /// The wall clock now, µs since the Unix epoch (signing timestamps never fall behind it).
    pub fn set_wall_clock(&mut self, unix_us: u64, sysid: u8) {
        let mut out = Outbox::new(sysid, AUTOPILOT_COMPONENT);
        self.signing.set_wall_clock(unix_us, &mut out);
        self.send(out);
    }

    /// Whether every outgoing frame is signed and incoming ones are checked.
    pub fn signing_keyed(&self) -> bool {
        self.signing.is_keyed()
    }

    /// Frames dropped by the signing policy so far.
    pub fn signing_drops(&self) -> DropCounts {
        self.signing.drops()
    }

    /// `--signing-key`: a key at start (persisted like one set over MAVLink).
    pub fn provision_key(&mut self, key: [u8; 32]) {
        self.signing.provision_key(key);
    }

    /// The key persisted in the state directory (TOML): restored one minute past its
    /// timestamp. Returns why it was not usable.
    pub fn restore_signing(&mut self, text: &str) -> Result<(), String> {
        self.signing.restore(text)
    }

    /// The key and timestamp to persist, if they changed: Some(Some(toml)) to write,
    /// Some(None) to remove (signing turned off).
    pub fn take_signing_to_persist(&mut self) -> Option<Option<String>> {
        self.signing.take_to_persist()
    }

    /// The mission persisted in the state directory (TOML, as `take_mission_to_persist` wrote
    /// it): stored and handed to the autopilot. Returns its size, or why it was not usable.
    pub fn restore_mission(&mut self, text: &str, v: &mut SimVehicle) -> Result<usize, String> {
        self.missions.restore(text, v)
    }

    /// Hands the stored mission to a new vehicle (after a reboot).
    pub fn install_mission(&self, v: &mut SimVehicle) {
        self.missions.install(v);
    }

    /// The stored mission as TOML, if it changed since the last call.
    pub fn take_mission_to_persist(&mut self) -> Option<String> {
        self.missions.take_to_persist()
    }

    /// Whether a client asked for a reboot (the caller replaces the vehicle).
    pub fn take_reboot_request(&mut self) -> bool {
        self.commands.take_reboot_request()
    }

    /// Whether PREFLIGHT_REBOOT_SHUTDOWN asked for a shutdown since the last call.
    pub fn take_shutdown_request(&mut self) -> bool {
        self.commands.take_shutdown_request()
    }

    /// Sends what a call queued: numbered, signed, in its order.
    fn send(&mut self, out: Outbox) {
        self.wire.send(out, &mut self.links, &mut self.signing);
    }
}
