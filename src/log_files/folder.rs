//! One folder of numbered DataFlash logs, as AP_Logger_File keeps them: the log being written,
//! LASTLOG.TXT, and the logs the log protocol lists, reads and erases (`LogStore`).
//!
//! Reading the log being written stops it first (AP_Logger_File::get_log_data does): the
//! writer learns so from `take_stopped` and starts a new log when it has something to write.

use std::fs::File;
use std::io::{BufWriter, Read as _, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};

use super::numbering::{self, Catalogue, LASTLOG, LastLog};
use crate::files::write_atomically;
use crate::mavlink::{LogInfo, LogRead, LogStore};

/// The log being written.
struct Writing {
    number: u16,
    file: BufWriter<File>,
    /// Bytes handed to `file` so far (some may still be in its buffer).
    size: u64,
}

/// A folder of logs (created with the first log).
pub struct LogFolder {
    dir: PathBuf,
    /// What the folder holds, read once and kept up to date by this writer.
    catalogue: Option<Catalogue>,
    writing: Option<Writing>,
    reading: Option<(u16, File)>,
    /// The log being written was closed by a download or an erase since the last look.
    stopped: bool,
}

impl LogFolder {
    pub fn new(dir: PathBuf) -> Self {
        Self {
            dir,
            catalogue: None,
            writing: None,
            reading: None,
            stopped: false,
        }
    }

    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// Whether a log is open for writing.
    pub fn is_writing(&self) -> bool {
        self.writing.is_some()
    }

    /// Whether the log being written was closed by the log protocol since the last call.
    pub fn take_stopped(&mut self) -> bool {
        std::mem::take(&mut self.stopped)
    }

    /// The folder's logs, read from the disk the first time (a folder that cannot be read
    /// holds none).
    fn catalogue(&mut self) -> &mut Catalogue {
        let dir = &self.dir;
        self.catalogue.get_or_insert_with(|| read_catalogue(dir))
    }

    /// Starts a new log (start_new_log): the next number, or the last one again if that log
    /// is empty; LASTLOG.TXT names it. Returns its path.
    pub fn start(&mut self) -> std::io::Result<PathBuf> {
        self.stop();
        std::fs::create_dir_all(&self.dir)?;
        let catalogue = self.catalogue();
        let number = numbering::next_number(catalogue.last, catalogue.size(catalogue.last));
        let path = self.dir.join(numbering::file_name(number));
        if self.reading.as_ref().is_some_and(|(n, _)| *n == number) {
            self.reading = None;
        }
        let file = File::create(&path)?;
        let last = LastLog {
            number,
            discard: false,
        };
        write_atomically(&self.dir.join(LASTLOG), &last.text())?;
        let catalogue = self.catalogue();
        catalogue.last = number;
        catalogue.files.insert(number, 0);
        self.writing = Some(Writing {
            number,
            file: BufWriter::with_capacity(64 * 1024, file),
            size: 0,
        });
        Ok(path)
    }

    /// Bytes for the log being written (none open: nothing).
    pub fn append(&mut self, bytes: &[u8]) -> std::io::Result<()> {
        let Some(w) = self.writing.as_mut() else {
            return Ok(());
        };
        w.file.write_all(bytes)?;
        w.size += bytes.len() as u64;
        let (number, size) = (w.number, w.size);
        self.catalogue().files.insert(number, size);
        Ok(())
    }

    /// What was written reaches the file.
    pub fn flush(&mut self) -> std::io::Result<()> {
        match self.writing.as_mut() {
            Some(w) => w.file.flush(),
            None => Ok(()),
        }
    }

    /// Closes the log being written.
    pub fn stop(&mut self) {
        if let Some(mut w) = self.writing.take()
            && let Err(e) = w.file.flush()
        {
            tracing::warn!("{}: cannot write the log: {e}", self.dir.display());
        }
    }

    /// Deletes log `number` (a LOG_DISARMED 3 log in which the vehicle never armed).
    pub fn discard(&mut self, number: u16) {
        if self.writing.as_ref().is_some_and(|w| w.number == number) {
            self.stop();
        }
        let _ = std::fs::remove_file(self.dir.join(numbering::file_name(number)));
        self.catalogue().files.remove(&number);
    }

    /// The number of the log being written.
    pub fn writing_number(&self) -> Option<u16> {
        self.writing.as_ref().map(|w| w.number)
    }

    fn stop_for_protocol(&mut self) {
        if self.writing.is_some() {
            self.stop();
            self.stopped = true;
        }
    }

    fn read_at(&mut self, number: u16, offset: u32, buf: &mut [u8]) -> std::io::Result<usize> {
        if self.reading.as_ref().is_none_or(|(n, _)| *n != number) {
            let file = File::open(self.dir.join(numbering::file_name(number)))?;
            self.reading = Some((number, file));
        }
        let (_, file) = self.reading.as_mut().expect("opened above");
        file.seek(SeekFrom::Start(u64::from(offset)))?;
        let mut n = 0;
        while n < buf.len() {
            match file.read(&mut buf[n..])? {
                0 => break,
                k => n += k,
            }
        }
        Ok(n)
    }
}

/// LASTLOG.TXT and the log files of `dir` (find_last_log, and a stat of each log).
fn read_catalogue(dir: &Path) -> Catalogue {
    let last = std::fs::read_to_string(dir.join(LASTLOG))
        .map(|t| LastLog::parse(&t).number)
        .unwrap_or(0);
    let mut catalogue = Catalogue {
        last,
        ..Catalogue::default()
    };
    let Ok(entries) = std::fs::read_dir(dir) else {
        return catalogue;
    };
    for entry in entries.flatten() {
        let name = entry.file_name();
        if let Some(number) = name.to_str().and_then(numbering::number_of)
            && let Ok(meta) = entry.metadata()
            && meta.is_file()
        {
            catalogue.files.insert(number, meta.len());
        }
    }
    catalogue
}

/// Seconds since the Unix epoch of a file's last change (0: unknown).
fn modified_utc(path: &Path) -> u32 {
    std::fs::metadata(path)
        .and_then(|m| m.modified())
        .ok()
        .and_then(|t| t.duration_since(std::time::UNIX_EPOCH).ok())
        .map_or(0, |d| u32::try_from(d.as_secs()).unwrap_or(u32::MAX))
}

impl LogStore for LogFolder {
    fn count(&mut self) -> u16 {
        self.catalogue().count()
    }

    fn info(&mut self, id: u16) -> LogInfo {
        let catalogue = self.catalogue();
        let Some(number) = catalogue.number(id) else {
            return LogInfo::default();
        };
        let size = catalogue.size(number);
        LogInfo {
            size: u32::try_from(size).unwrap_or(u32::MAX),
            time_utc: modified_utc(&self.dir.join(numbering::file_name(number))),
        }
    }

    fn read(&mut self, id: u16, offset: u32, buf: &mut [u8]) -> LogRead {
        let Some(number) = self.catalogue().number(id) else {
            return LogRead::Failed;
        };
        if self.writing_number() == Some(number) {
            self.stop_for_protocol();
        }
        match self.read_at(number, offset, buf) {
            Ok(n) => LogRead::Bytes(n),
            Err(e) => {
                tracing::warn!("{}: log {number} cannot be read: {e}", self.dir.display());
                LogRead::Failed
            }
        }
    }

    /// EraseAll: the log being written closes, every log and LASTLOG.TXT go.
    fn erase(&mut self) {
        self.stop_for_protocol();
        self.reading = None;
        let numbers: Vec<u16> = self.catalogue().files.keys().copied().collect();
        for number in numbers {
            let path = self.dir.join(numbering::file_name(number));
            if let Err(e) = std::fs::remove_file(&path) {
                tracing::warn!("{}: cannot erase: {e}", path.display());
            }
        }
        let _ = std::fs::remove_file(self.dir.join(LASTLOG));
        self.catalogue = Some(Catalogue::default());
    }

    fn end_transfer(&mut self) {
        self.reading = None;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn read_all(folder: &mut LogFolder, id: u16) -> Vec<u8> {
        let mut out = Vec::new();
        let mut buf = [0u8; 90];
        loop {
            match folder.read(id, out.len() as u32, &mut buf) {
                LogRead::Bytes(0) => return out,
                LogRead::Bytes(n) => out.extend_from_slice(&buf[..n]),
                other => panic!("{other:?}"),
            }
        }
    }

    #[test]
    fn logs_are_numbered_listed_read_and_erased_as_ardupilot_keeps_them() {
        let dir = tempfile::tempdir().unwrap();
        let logs = dir.path().join("logs");
        let mut folder = LogFolder::new(logs.clone());
        assert_eq!(folder.count(), 0);
        let first = folder.start().unwrap();
        assert_eq!(first, logs.join("00000001.BIN"));
        folder.append(&[1; 1000]).unwrap();
        folder.start().unwrap();
        folder.append(&[2; 10]).unwrap();
        assert_eq!(
            std::fs::read_to_string(logs.join(LASTLOG)).unwrap(),
            "2\r\n"
        );
        assert_eq!(folder.count(), 2);
        assert_eq!(folder.info(1).size, 1000);
        // The log being written is listed with what was handed to it.
        assert_eq!(folder.info(2).size, 10);
        assert!(folder.info(2).time_utc > 1_700_000_000);
        // Reading it stops it, once.
        assert_eq!(read_all(&mut folder, 2), [2; 10]);
        assert!(!folder.is_writing());
        assert!(folder.take_stopped());
        assert!(!folder.take_stopped());
        assert_eq!(read_all(&mut folder, 1), [1; 1000]);
        assert_eq!(folder.read(3, 0, &mut [0; 90]), LogRead::Failed);
        // A new folder over the same files sees the same list.
        let mut again = LogFolder::new(logs.clone());
        assert_eq!((again.count(), again.info(1).size), (2, 1000));
        // An empty last log is reused.
        folder.start().unwrap();
        folder.stop();
        assert_eq!(folder.start().unwrap(), logs.join("00000003.BIN"));
        folder.stop();
        folder.erase();
        assert_eq!(folder.count(), 0);
        assert!(!logs.join(LASTLOG).exists());
        assert!(!logs.join("00000001.BIN").exists());
        assert_eq!(LogFolder::new(logs.clone()).count(), 0);
        assert_eq!(folder.start().unwrap(), logs.join("00000001.BIN"));
    }

    #[test]
    fn a_discarded_log_leaves_the_list() {
        let dir = tempfile::tempdir().unwrap();
        let mut folder = LogFolder::new(dir.path().to_path_buf());
        folder.start().unwrap();
        folder.append(b"abc").unwrap();
        folder.discard(1);
        assert!(!folder.is_writing());
        assert!(!dir.path().join("00000001.BIN").exists());
        // LASTLOG.TXT still names it: the next log takes its number again.
        assert_eq!(folder.start().unwrap(), dir.path().join("00000001.BIN"));
    }
}
