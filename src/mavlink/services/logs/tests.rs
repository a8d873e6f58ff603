//! The log protocol against logs in memory: what a GCS hears, message by message.

use super::*;
use crate::mavlink::outbox::{Body, Sent, To};

/// Logs in memory; `id` 1 is `logs[0]`.
#[derive(Default)]
struct Memory {
    logs: Vec<Vec<u8>>,
    erased: bool,
    ended: u32,
}

impl LogStore for Memory {
    fn count(&mut self) -> u16 {
        self.logs.len() as u16
    }
    fn info(&mut self, id: u16) -> LogInfo {
        LogInfo {
            size: self.logs[usize::from(id) - 1].len() as u32,
            time_utc: 1_700_000_000 + u32::from(id),
        }
    }
    fn read(&mut self, id: u16, offset: u32, buf: &mut [u8]) -> Read {
        let log = &self.logs[usize::from(id) - 1];
        let from = (offset as usize).min(log.len());
        let n = buf.len().min(log.len() - from);
        buf[..n].copy_from_slice(&log[from..from + n]);
        Read::Bytes(n)
    }
    fn erase(&mut self) {
        self.logs.clear();
        self.erased = true;
    }
    fn end_transfer(&mut self) {
        self.ended += 1;
    }
}

const GCS: Peer = Peer {
    link: LinkId(7),
    system: 255,
    component: 190,
};
const OTHER: Peer = Peer {
    link: LinkId(8),
    system: 255,
    component: 191,
};

fn log_of(len: usize) -> Vec<u8> {
    (0..len).map(|i| (i * 7 % 251) as u8).collect()
}

fn store_of(logs: Vec<Vec<u8>>) -> Memory {
    Memory {
        logs,
        ..Memory::default()
    }
}

type SentTo = (LinkId, MavMessage);

/// One serve at `us` of simulated time: the messages sent, with their link.
fn serve(s: &mut LogService, store: &mut Memory, armed: bool, us: u64) -> Vec<SentTo> {
    let mut out = Outbox::new(1, 1);
    s.serve(store, armed, SimTime::from_micros(us), &mut out);
    out.into_items()
        .into_iter()
        .map(|Sent { to, body, .. }| match (to, body) {
            (To::Link(l), Body::Message(m)) => (l, m),
            other => panic!("unexpected {other:?}"),
        })
        .collect()
}

/// Serves tick after tick from `from_us` until the service is idle: every message sent.
fn drain(s: &mut LogService, store: &mut Memory, from_us: u64) -> Vec<SentTo> {
    let mut sent = Vec::new();
    let mut t = from_us;
    for _ in 0..10_000 {
        sent.extend(serve(s, store, false, t));
        if !s.busy() {
            return sent;
        }
        t += TICK_US;
    }
    panic!("never idle");
}

fn list(start: u16, end: u16) -> LOG_REQUEST_LIST_DATA {
    LOG_REQUEST_LIST_DATA {
        target_system: 1,
        target_component: 1,
        start,
        end,
    }
}

fn data(id: u16, ofs: u32, count: u32) -> LOG_REQUEST_DATA_DATA {
    LOG_REQUEST_DATA_DATA {
        target_system: 1,
        target_component: 1,
        id,
        ofs,
        count,
    }
}

/// (id, num_logs, last_log_num, size) of every LOG_ENTRY.
fn entries(sent: &[SentTo]) -> Vec<(u16, u16, u16, u32)> {
    sent.iter()
        .filter_map(|(_, m)| match m {
            MavMessage::LOG_ENTRY(e) => Some((e.id, e.num_logs, e.last_log_num, e.size)),
            _ => None,
        })
        .collect()
}

/// The bytes of every LOG_DATA placed at its offset, and the counts in order.
fn assemble(sent: &[SentTo]) -> (Vec<u8>, Vec<u8>) {
    let mut file = Vec::new();
    let mut counts = Vec::new();
    for (_, m) in sent {
        if let MavMessage::LOG_DATA(d) = m {
            let n = usize::from(d.count);
            let end = d.ofs as usize + n;
            if file.len() < end {
                file.resize(end, 0);
            }
            file[d.ofs as usize..end].copy_from_slice(&d.data[..n]);
            assert!(d.data[n..].iter().all(|&b| b == 0), "padding is zero");
            counts.push(d.count);
        }
    }
    (file, counts)
}

fn texts(sent: &[SentTo]) -> Vec<(LinkId, MavSeverity, String)> {
    sent.iter()
        .filter_map(|(l, m)| match m {
            MavMessage::STATUSTEXT(t) => {
                Some((*l, t.severity, t.text.to_str().unwrap().to_string()))
            }
            _ => None,
        })
        .collect()
}

#[test]
fn a_vehicle_without_logs_answers_it_has_none() {
    let mut s = LogService::default();
    let mut store = Memory::default();
    s.request_list(GCS, &list(0, 0xFFFF));
    let sent = serve(&mut s, &mut store, false, 0);
    assert_eq!(sent.len(), 1);
    assert_eq!(sent[0].0, GCS.link);
    assert_eq!(entries(&sent), [(0, 0, 0, 0)]);
    assert!(!s.busy());
}

#[test]
fn a_listing_sends_one_entry_per_tick_oldest_first() {
    let mut s = LogService::default();
    let mut store = store_of(vec![log_of(100), log_of(2000), log_of(5)]);
    s.request_list(GCS, &list(0, 0xFFFF));
    // The first entry goes at once, the next ones at the following 2.5 ms ticks.
    let first = serve(&mut s, &mut store, false, 0);
    assert_eq!(entries(&first), [(1, 3, 3, 100)]);
    assert_eq!(entries(&serve(&mut s, &mut store, false, 0)), []);
    let rest = drain(&mut s, &mut store, TICK_US);
    assert_eq!(entries(&rest), [(2, 3, 3, 2000), (3, 3, 3, 5)]);
    let MavMessage::LOG_ENTRY(e) = &first[0].1 else {
        unreachable!()
    };
    assert_eq!(e.time_utc, 1_700_000_001);
}

#[test]
fn a_listing_past_the_logs_or_at_an_empty_one_closes_with_entry_zero() {
    let mut s = LogService::default();
    let mut store = store_of(vec![log_of(10), Vec::new(), log_of(30)]);
    s.request_list(GCS, &list(0, 0xFFFF));
    assert_eq!(
        entries(&drain(&mut s, &mut store, 0)),
        [(1, 3, 3, 10), (0, 3, 0, 0)]
    );
    s.request_list(GCS, &list(9, 12));
    assert_eq!(
        entries(&drain(&mut s, &mut store, 1_000_000)),
        [(0, 3, 0, 0)]
    );
    // A first id past the last: on to the last log, then the closing entry.
    s.request_list(GCS, &list(3, 1));
    assert_eq!(
        entries(&drain(&mut s, &mut store, 2_000_000)),
        [(3, 3, 1, 30), (0, 3, 0, 0)]
    );
}

#[test]
fn a_download_is_byte_identical_at_forty_pieces_a_tick() {
    let log = log_of(90 * 100 + 17);
    let mut s = LogService::default();
    let mut store = store_of(vec![log.clone()]);
    s.request_data(GCS, &data(1, 0, u32::MAX));
    let mut sent = serve(&mut s, &mut store, false, 0);
    assert_eq!(sent.len(), DATA_PER_TICK);
    sent.extend(drain(&mut s, &mut store, TICK_US));
    let (file, counts) = assemble(&sent);
    assert_eq!(file, log);
    assert_eq!(counts.len(), 101);
    assert_eq!(counts.last(), Some(&17));
    assert_eq!(store.ended, 1);
}

#[test]
fn requests_are_cut_to_the_log_and_past_its_end_get_count_zero() {
    let log = log_of(1000);
    let mut s = LogService::default();
    let mut store = store_of(vec![log.clone()]);
    // A QGC-sized chunk from the middle, longer than what is left.
    s.request_data(GCS, &data(1, 900, 46_080));
    let (file, counts) = assemble(&drain(&mut s, &mut store, 0));
    assert_eq!(counts, [90, 10]);
    assert_eq!(&file[900..], &log[900..]);
    // A whole number of pieces ends with the last byte, without an empty piece.
    s.request_data(GCS, &data(1, 0, 180));
    assert_eq!(assemble(&drain(&mut s, &mut store, 1_000_000)).1, [90, 90]);
    s.request_data(GCS, &data(1, 1000, 90));
    assert_eq!(assemble(&drain(&mut s, &mut store, 2_000_000)).1, [0]);
    s.request_data(GCS, &data(1, u32::MAX, u32::MAX));
    assert_eq!(assemble(&drain(&mut s, &mut store, 3_000_000)).1, [0]);
    // Ids that name no log are not answered.
    for id in [0, 2, u16::MAX] {
        s.request_data(GCS, &data(id, 0, 90));
        assert!(drain(&mut s, &mut store, 4_000_000).is_empty());
    }
}

#[test]
fn while_armed_nothing_is_served_and_the_gcs_is_told_once() {
    let mut s = LogService::default();
    let mut store = store_of(vec![log_of(10)]);
    s.request_list(GCS, &list(0, 0xFFFF));
    s.request_list(GCS, &list(0, 0xFFFF));
    let sent = serve(&mut s, &mut store, true, 0);
    assert_eq!(sent.len(), 1);
    assert_eq!(
        texts(&sent),
        [(
            GCS.link,
            MavSeverity::MAV_SEVERITY_ERROR,
            "Disarm for log download".to_string()
        )]
    );
    s.erase(GCS);
    assert!(serve(&mut s, &mut store, true, TICK_US).is_empty());
    assert!(!store.erased);
    s.request_list(GCS, &list(0, 0xFFFF));
    assert_eq!(
        entries(&serve(&mut s, &mut store, false, 2 * TICK_US)),
        [(1, 1, 1, 10)]
    );
}

#[test]
fn a_transfer_pauses_while_armed_and_goes_on_after() {
    let log = log_of(90 * 200);
    let mut s = LogService::default();
    let mut store = store_of(vec![log.clone()]);
    s.request_data(GCS, &data(1, 0, u32::MAX));
    let mut sent = serve(&mut s, &mut store, false, 0);
    assert!(serve(&mut s, &mut store, true, TICK_US).is_empty());
    assert!(s.busy());
    sent.extend(drain(&mut s, &mut store, 2 * TICK_US));
    assert_eq!(assemble(&sent).0, log);
}

#[test]
fn another_link_hears_a_download_is_in_progress_the_same_link_nothing() {
    let mut s = LogService::default();
    let mut store = store_of(vec![log_of(90 * 1000)]);
    s.request_data(GCS, &data(1, 0, u32::MAX));
    serve(&mut s, &mut store, false, 0);
    s.request_data(GCS, &data(1, 0, 90));
    s.request_data(OTHER, &data(1, 0, 90));
    s.request_list(OTHER, &list(0, 0xFFFF));
    let sent = serve(&mut s, &mut store, false, 0);
    let busy = (
        OTHER.link,
        MavSeverity::MAV_SEVERITY_INFO,
        "Log download in progress".to_string(),
    );
    assert_eq!(texts(&sent), [busy.clone(), busy]);
    // LOG_REQUEST_END stops it: nothing more is sent.
    s.request_end(GCS);
    assert!(serve(&mut s, &mut store, false, TICK_US).is_empty());
    assert!(!s.busy());
    assert_eq!(store.ended, 1);
}

#[test]
fn erase_is_done_and_not_acknowledged() {
    let mut s = LogService::default();
    let mut store = store_of(vec![log_of(10)]);
    s.erase(GCS);
    assert!(serve(&mut s, &mut store, false, 0).is_empty());
    assert!(store.erased);
    s.request_list(GCS, &list(0, 0xFFFF));
    assert_eq!(
        entries(&serve(&mut s, &mut store, false, TICK_US)),
        [(0, 0, 0, 0)]
    );
}

#[test]
fn a_flood_of_requests_is_bounded() {
    let mut s = LogService::default();
    let mut store = store_of(vec![log_of(90), log_of(90), log_of(90)]);
    for _ in 0..10_000 {
        s.request_list(GCS, &list(0, 0xFFFF));
    }
    assert_eq!(s.queue.len(), MAX_QUEUED);
    // One listing runs; the other requests hear that it is in progress.
    let sent = serve(&mut s, &mut store, false, 0);
    assert_eq!(entries(&sent).len(), 1);
    assert_eq!(texts(&sent).len(), MAX_QUEUED - 1);
}

#[test]
fn a_long_turn_catches_up_a_few_ticks_only() {
    let mut s = LogService::default();
    let mut store = store_of(vec![log_of(90 * 10_000)]);
    s.request_data(GCS, &data(1, 0, u32::MAX));
    assert_eq!(serve(&mut s, &mut store, false, 0).len(), DATA_PER_TICK);
    // A turn that covered a whole second sends at most MAX_TICKS_PER_SERVE ticks' worth.
    let sent = serve(&mut s, &mut store, false, 1_000_000);
    assert_eq!(sent.len(), DATA_PER_TICK * MAX_TICKS_PER_SERVE as usize);
}

#[test]
fn a_listing_goes_on_after_the_vehicle_clock_starts_again() {
    let mut s = LogService::default();
    let mut store = store_of(vec![log_of(10), log_of(20)]);
    s.request_list(GCS, &list(0, 0xFFFF));
    assert_eq!(
        entries(&serve(&mut s, &mut store, false, 0)),
        [(1, 2, 2, 10)]
    );
    assert_eq!(
        entries(&serve(&mut s, &mut store, false, 30_000_000)),
        [(2, 2, 2, 20)]
    );
    // A reboot: simulated time is small again, and the next listing runs at once.
    s.request_list(GCS, &list(0, 0xFFFF));
    assert_eq!(
        entries(&serve(&mut s, &mut store, false, 1_000)),
        [(1, 2, 2, 10)]
    );
    assert_eq!(
        entries(&serve(&mut s, &mut store, false, 1_000 + TICK_US)),
        [(2, 2, 2, 20)]
    );
}
