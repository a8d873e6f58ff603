//! ArduPilot's log names and numbers (AP_Logger_File.cpp), pure: `logs/00000001.BIN` …, the
//! last number in `LASTLOG.TXT` ("7\r\n", "7D\r\n" for a LOG_DISARMED 3 log not yet armed in),
//! a new log's number (the last one again if it is empty, else the next, after 500 back to 1),
//! how many logs there are (every number up to the last, plus those above it left from before
//! a wrap) and which file a list entry names (1 is the oldest).

use std::collections::BTreeMap;

/// The marker file beside the logs.
pub const LASTLOG: &str = "LASTLOG.TXT";
/// LOG_MAX_FILES's default (and ceiling): numbers go 1 ..= this, then round again.
pub const MAX_LOGS: u16 = 500;

/// A log's file name: its number in eight digits, `.BIN`.
pub fn file_name(number: u16) -> String {
    format!("{number:08}.BIN")
}

/// The number of a file that is a log (AP_Logger_File::dirent_to_log_num): a name of at least
/// five characters ending in `.BIN`, read as the decimal number it starts with, at most
/// `MAX_LOGS` (a name without a number reads as 0, which no list counts).
pub fn number_of(name: &str) -> Option<u16> {
    if name.len() < 5 || !name.ends_with(".BIN") {
        return None;
    }
    let digits: String = name.chars().take_while(char::is_ascii_digit).collect();
    let n = digits.parse::<u32>().ok()?;
    u16::try_from(n)
        .ok()
        .filter(|&n| (1..=MAX_LOGS).contains(&n))
}

/// What LASTLOG.TXT says.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct LastLog {
    /// The newest log's number (0: none yet).
    pub number: u16,
    /// The log was started under LOG_DISARMED 3 and the vehicle has not armed in it: the next
    /// boot deletes it.
    pub discard: bool,
}

impl LastLog {
    /// As find_last_log reads it: the leading number (strtol: blanks, then digits; anything
    /// else 0), and `D` right after it marks the discard.
    pub fn parse(text: &str) -> Self {
        let rest = text.trim_start();
        let digits: String = rest.chars().take_while(char::is_ascii_digit).collect();
        let number = digits
            .parse::<u64>()
            .ok()
            .and_then(|n| u16::try_from(n).ok())
            .unwrap_or(0);
        let discard = rest[digits.len()..].starts_with('D');
        Self { number, discard }
    }

    /// The file's text, as write_lastlog_file writes it.
    pub fn text(&self) -> String {
        format!("{}{}\r\n", self.number, if self.discard { "D" } else { "" })
    }
}

/// A new log's number (start_new_log): the last number again when that log is empty (or
/// missing), else the next one, and 1 after `MAX_LOGS`.
pub fn next_number(last: u16, last_size: u64) -> u16 {
    let n = if last == 0 || last_size > 0 {
        last.saturating_add(1)
    } else {
        last
    };
    if n > MAX_LOGS { 1 } else { n }
}

/// The log files there are (number → size), and what LASTLOG.TXT says: the list GCSs see.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Catalogue {
    pub last: u16,
    pub files: BTreeMap<u16, u64>,
}

impl Catalogue {
    /// The smallest number above the last one (logs left from before the numbers wrapped).
    fn wrapped_from(&self) -> Option<u16> {
        self.files
            .range(self.last.saturating_add(1)..)
            .next()
            .map(|(n, _)| *n)
    }

    /// How many logs a GCS is told of (get_num_logs): every number up to the last, whether its
    /// file is there or not, and those above it.
    pub fn count(&self) -> u16 {
        let above = self.wrapped_from().map_or(0, |n| MAX_LOGS - n + 1);
        self.last + above
    }

    /// The log number list entry `entry` (1 ..= count) names: the oldest first.
    pub fn number(&self, entry: u16) -> Option<u16> {
        if entry == 0 || entry > self.count() {
            return None;
        }
        let oldest = self.wrapped_from().unwrap_or(1);
        let zero_based = (u32::from(oldest) - 1 + u32::from(entry) - 1) % u32::from(MAX_LOGS);
        u16::try_from(zero_based + 1).ok()
    }

    /// The size of log `number`'s file (0 when there is none, as a failed stat reads).
    pub fn size(&self, number: u16) -> u64 {
        self.files.get(&number).copied().unwrap_or(0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_eight_digits_and_read_back() {
        assert_eq!(file_name(1), "00000001.BIN");
        assert_eq!(file_name(500), "00000500.BIN");
        assert_eq!(number_of("00000007.BIN"), Some(7));
        assert_eq!(number_of("7.BIN"), Some(7)); // strtoul reads any number of digits
        assert_eq!(number_of("00000007.bin"), None);
        assert_eq!(number_of("00000501.BIN"), None);
        assert_eq!(number_of(".BIN"), None);
        assert_eq!(number_of("LOG.BIN"), None);
        assert_eq!(number_of("00000000.BIN"), None);
        assert_eq!(number_of("LASTLOG.TXT"), None);
    }

    #[test]
    fn lastlog_reads_its_number_and_discard_mark() {
        assert_eq!(
            LastLog::parse("12\r\n"),
            LastLog {
                number: 12,
                discard: false
            }
        );
        assert_eq!(
            LastLog::parse("3D\r\n"),
            LastLog {
                number: 3,
                discard: true
            }
        );
        assert_eq!(LastLog::parse("garbage"), LastLog::default());
        assert_eq!(LastLog::parse("99999999"), LastLog::default());
        let marked = LastLog {
            number: 4,
            discard: true,
        };
        assert_eq!(marked.text(), "4D\r\n");
        assert_eq!(LastLog::parse(&marked.text()), marked);
    }

    #[test]
    fn a_new_log_takes_the_next_number_or_reuses_an_empty_last_one() {
        assert_eq!(next_number(0, 0), 1);
        assert_eq!(next_number(1, 5000), 2);
        assert_eq!(next_number(2, 0), 2);
        assert_eq!(next_number(MAX_LOGS, 10), 1);
    }

    #[test]
    fn the_list_counts_up_to_the_last_and_wraps_oldest_first() {
        let plain = Catalogue {
            last: 3,
            files: [(1, 10), (3, 30)].into(),
        };
        assert_eq!(plain.count(), 3); // 2 is missing, and still listed (size 0)
        assert_eq!(
            (1..=3).map(|e| plain.number(e)).collect::<Vec<_>>(),
            [Some(1), Some(2), Some(3)]
        );
        assert_eq!(plain.size(2), 0);
        assert_eq!(plain.number(0), None);
        assert_eq!(plain.number(4), None);
        let wrapped = Catalogue {
            last: 2,
            files: [(1, 1), (2, 2), (499, 9), (500, 5)].into(),
        };
        assert_eq!(wrapped.count(), 4);
        assert_eq!(
            (1..=4)
                .map(|e| wrapped.number(e).unwrap())
                .collect::<Vec<_>>(),
            [499, 500, 1, 2]
        );
        assert_eq!(Catalogue::default().count(), 0);
    }
}
