//! Shard files and their merge.
//!
//! `shard-K-of-N.jsonl` is JSON Lines, written as the shard runs:
//!
//! 1. a header: `{"format": "sac-sim campaign shard", "version": 1, "meta": {…},
//!    "campaign_digest": "…", "shard": {"index": K, "count": N}}` — the campaign it belongs to
//!    and [`CampaignMeta::digest`] of it;
//! 2. one [`RunRecord`] per line, in index order;
//! 3. a trailer `{"end": {"records": n, "digest": "…"}}`: the number of records and the FNV-1a 64
//!    of every byte before the trailer.
//!
//! [`ShardSet`] reads a complete set of shards of one campaign *together*, record by record in index
//! order (run i comes from shard i mod N), and checks as it goes: the header's digest against its
//! meta, every shard against the first, each record's index and seed (recomputed from the
//! campaign seed), its results matched to the campaign's controllers by name, its values
//! consistent (a bounded run has finite metrics within the bound), and each file's trailer. An
//! edited, truncated, reordered or foreign shard is refused with the file and the line. The digest
//! catches edits and mix-ups, not forgery: it is a fingerprint, not a signature.

use std::fs::File;
use std::io::{BufRead, BufReader, Write};
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::{CampaignMeta, ControllerResult, RunRecord, Shard, run_seed};
use crate::Error;
use crate::limits::MAX_SHARD_LINE_BYTES;

/// The header's `format`.
pub const SHARD_FORMAT: &str = "sac-sim campaign shard";
/// The header's `version`.
pub const SHARD_VERSION: u32 = 1;

/// The first line of a shard file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ShardHeader {
    /// [`SHARD_FORMAT`].
    pub format: String,
    /// [`SHARD_VERSION`].
    pub version: u32,
    /// The campaign.
    pub meta: CampaignMeta,
    /// [`CampaignMeta::digest`] of `meta`.
    pub campaign_digest: String,
    /// Which shard.
    pub shard: Shard,
}

/// The last line's contents.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ShardEnd {
    /// Records in the file.
    pub records: u64,
    /// FNV-1a 64 of every byte before the trailer, as 16 hex digits.
    pub digest: String,
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct EndLine {
    end: ShardEnd,
}

/// The file name of shard `shard`.
pub fn shard_file_name(shard: Shard) -> String {
    format!("shard-{}-of-{}.jsonl", shard.index, shard.count)
}

/// Writes a shard file record by record.
#[derive(Debug)]
pub struct ShardWriter<W: Write> {
    w: W,
    hash: u64,
    records: u64,
}

impl<W: Write> ShardWriter<W> {
    /// Writes the header of `shard` of the campaign `meta`.
    pub fn new(w: W, meta: &CampaignMeta, shard: Shard) -> Result<Self, Error> {
        let header = ShardHeader {
            format: SHARD_FORMAT.into(),
            version: SHARD_VERSION,
            meta: meta.clone(),
            campaign_digest: meta.digest(),
            shard,
        };
        let mut s = Self {
            w,
            hash: sac_scalar::FNV1A64_OFFSET_BASIS,
            records: 0,
        };
        s.line(&header)?;
        Ok(s)
    }

    fn line<T: Serialize>(&mut self, value: &T) -> Result<(), Error> {
        let mut text = serde_json::to_string(value).map_err(|e| Error::write(SHARD_FILE, e))?;
        text.push('\n');
        self.hash = sac_scalar::fnv1a64_update(self.hash, text.as_bytes());
        self.w
            .write_all(text.as_bytes())
            .map_err(|e| Error::write(SHARD_FILE, e))
    }

    /// Appends one record.
    pub fn push(&mut self, record: &RunRecord) -> Result<(), Error> {
        self.records += 1;
        self.line(record)
    }

    /// Writes the trailer and flushes.
    pub fn finish(mut self) -> Result<(), Error> {
        let end = EndLine {
            end: ShardEnd {
                records: self.records,
                digest: format!("{:016x}", self.hash),
            },
        };
        let text = serde_json::to_string(&end).map_err(|e| Error::write(SHARD_FILE, e))? + "\n";
        self.w
            .write_all(text.as_bytes())
            .and_then(|()| self.w.flush())
            .map_err(|e| Error::write(SHARD_FILE, e))
    }
}

/// A shard file as the errors of its writer name it.
const SHARD_FILE: &str = "the shard file";

/// One open shard file, read a line at a time.
struct Reader {
    path: PathBuf,
    lines: BufReader<File>,
    line: usize,
    hash: u64,
    records: u64,
    buf: Vec<u8>,
}

impl Reader {
    fn open(path: &Path) -> Result<(Self, ShardHeader), Error> {
        let unreadable = |e| Error::io("cannot read shard file", path, e);
        let meta = std::fs::metadata(path).map_err(unreadable)?;
        if !meta.is_file() {
            return Err(Error::Campaign(format!(
                "shard file {} is not a regular file",
                path.display()
            )));
        }
        let file = File::open(path).map_err(unreadable)?;
        let mut r = Self {
            path: path.to_path_buf(),
            lines: BufReader::new(file),
            line: 0,
            hash: sac_scalar::FNV1A64_OFFSET_BASIS,
            records: 0,
            buf: Vec::new(),
        };
        let text = r
            .next_line()?
            .ok_or_else(|| r.fail("the file is empty, not a shard file of sac-sim campaign"))?;
        let header: ShardHeader = serde_json::from_str(&text)
            .map_err(|e| r.fail(&format!("not a shard file of sac-sim campaign: {e}")))?;
        if header.format != SHARD_FORMAT || header.version != SHARD_VERSION {
            return Err(r.fail(&format!(
                "format {:?} version {}, expected {SHARD_FORMAT:?} version {SHARD_VERSION}",
                header.format, header.version
            )));
        }
        if header.campaign_digest != header.meta.digest() {
            return Err(r.fail(
                "the campaign description does not match its digest: the header was edited",
            ));
        }
        let s = header.shard;
        if s.count == 0 || s.index >= s.count {
            return Err(r.fail(&format!("shard {}/{} does not exist", s.index, s.count)));
        }
        r.hash = sac_scalar::fnv1a64_update(r.hash, text.as_bytes());
        r.hash = sac_scalar::fnv1a64_update(r.hash, b"\n");
        Ok((r, header))
    }

    fn fail(&self, why: &str) -> Error {
        Error::Campaign(format!(
            "shard file {}, line {}: {why}",
            self.path.display(),
            self.line
        ))
    }

    /// The next line without its newline, at most [`MAX_SHARD_LINE_BYTES`]; `None` at the end.
    fn next_line(&mut self) -> Result<Option<String>, Error> {
        self.buf.clear();
        self.line += 1;
        let limit = MAX_SHARD_LINE_BYTES as u64 + 1;
        let n = std::io::Read::take(&mut self.lines, limit)
            .read_until(b'\n', &mut self.buf)
            .map_err(|e| self.fail(&format!("cannot read: {e}")))?;
        if n == 0 {
            return Ok(None);
        }
        if self.buf.last() != Some(&b'\n') {
            return Err(self.fail(if n as u64 >= limit {
                "line too long for a shard file"
            } else {
                "the file ends in the middle of a line (truncated)"
            }));
        }
        self.buf.pop();
        String::from_utf8(std::mem::take(&mut self.buf))
            .map(Some)
            .map_err(|_| self.fail("not UTF-8"))
    }

    /// The next record; it must be run `index` of the campaign.
    fn record(&mut self, meta: &CampaignMeta, index: u64) -> Result<RunRecord, Error> {
        let text = self
            .next_line()?
            .ok_or_else(|| self.fail(&format!("the file ends before run {index} (truncated)")))?;
        let mut r: RunRecord = serde_json::from_str(&text)
            .map_err(|e| self.fail(&format!("expected the record of run {index}: {e}")))?;
        self.hash = sac_scalar::fnv1a64_update(self.hash, text.as_bytes());
        self.hash = sac_scalar::fnv1a64_update(self.hash, b"\n");
        self.records += 1;
        if r.index != index {
            return Err(self.fail(&format!(
                "holds run {} where run {index} belongs: records were removed, added or reordered",
                r.index
            )));
        }
        if r.seed != run_seed(meta.seed, index) {
            return Err(self.fail(&format!(
                "run {index} has seed {}, but the campaign's seed {} gives it {}: the record was edited",
                r.seed,
                meta.seed,
                run_seed(meta.seed, index)
            )));
        }
        r.results = by_name(meta, std::mem::take(&mut r.results))
            .map_err(|why| self.fail(&format!("run {index}: {why}")))?;
        for c in &r.results {
            check_result(c, meta.bound_m)
                .map_err(|why| self.fail(&format!("run {index}, {}: {why}", c.controller)))?;
        }
        Ok(r)
    }

    /// The trailer, then the end of the file.
    fn finish(mut self) -> Result<(), Error> {
        let digest = format!("{:016x}", self.hash);
        let text = self
            .next_line()?
            .ok_or_else(|| self.fail("the file has no trailer (truncated)"))?;
        let end: EndLine = serde_json::from_str(&text).map_err(|e| {
            self.fail(&format!(
                "expected the trailer, found more records or another line: {e}"
            ))
        })?;
        if end.end.records != self.records {
            return Err(self.fail(&format!(
                "the trailer counts {} records, the file holds {}",
                end.end.records, self.records
            )));
        }
        if end.end.digest != digest {
            return Err(
                self.fail("the contents do not match the trailer's digest: the file was edited")
            );
        }
        if self.next_line()?.is_some() {
            return Err(self.fail("lines after the trailer"));
        }
        Ok(())
    }
}

/// `results` in the campaign's controller order: each controller exactly once, no other.
fn by_name(
    meta: &CampaignMeta,
    mut results: Vec<ControllerResult>,
) -> Result<Vec<ControllerResult>, String> {
    let mut ordered = Vec::with_capacity(meta.controllers.len());
    for name in &meta.controllers {
        let i = results
            .iter()
            .position(|c| &c.controller == name)
            .ok_or_else(|| format!("no result for controller {name}"))?;
        ordered.push(results.swap_remove(i));
    }
    match results.first() {
        None => Ok(ordered),
        Some(extra) => Err(format!(
            "a result for controller {} that the campaign does not run, or twice for one",
            extra.controller
        )),
    }
}

/// A result that cannot have come from a run: negative or missing metrics where the run was
/// bounded, a bound exceeded, a diverged run called bounded.
fn check_result(c: &ControllerResult, bound_m: f64) -> Result<(), String> {
    let metrics = [c.rms_error_m, c.max_overshoot_m, c.max_error_m];
    if metrics
        .iter()
        .flatten()
        .any(|v| !(v.is_finite() && *v >= 0.0))
    {
        return Err("a metric is negative".into());
    }
    if c.diverged_at_s
        .is_some_and(|t| !(t.is_finite() && t >= 0.0))
    {
        return Err("a negative divergence time".into());
    }
    if c.bounded {
        if c.diverged_at_s.is_some() || metrics.iter().any(Option::is_none) {
            return Err("marked bounded, but it diverged or has no metrics".into());
        }
        if c.max_error_m.is_some_and(|e| e > bound_m) {
            return Err(format!(
                "marked bounded, but its max error exceeds the campaign's bound of {bound_m} m"
            ));
        }
    }
    Ok(())
}

/// The shard files `shard-*.jsonl` in `dirs`.
fn shard_files(dirs: &[PathBuf]) -> Result<Vec<PathBuf>, Error> {
    let mut files = Vec::new();
    for dir in dirs {
        let entries =
            std::fs::read_dir(dir).map_err(|e| Error::io("cannot read shard directory", dir, e))?;
        let mut names: Vec<PathBuf> = entries
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| {
                p.file_name()
                    .and_then(|n| n.to_str())
                    .is_some_and(|n| n.starts_with("shard-") && n.ends_with(".jsonl"))
            })
            .collect();
        if names.is_empty() {
            return Err(Error::Campaign(format!(
                "{} holds no shard file (shard-K-of-N.jsonl, written by `sac-sim campaign --shard K/N`)",
                dir.display()
            )));
        }
        names.sort();
        files.extend(names);
    }
    Ok(files)
}

/// A complete set of shard files of one campaign, headers read and checked, open for
/// [`records`](Self::records).
pub struct ShardSet {
    meta: CampaignMeta,
    count: u64,
    readers: Vec<Reader>,
}

impl std::fmt::Debug for ShardSet {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ShardSet")
            .field("meta", &self.meta)
            .field("count", &self.count)
            .finish_non_exhaustive()
    }
}

impl ShardSet {
    /// Opens every shard file in `dirs` and checks that their headers describe every shard of
    /// one campaign exactly once; the error names the missing shards.
    pub fn open(dirs: &[PathBuf]) -> Result<Self, Error> {
        let files = shard_files(dirs)?;
        let mut readers: Vec<Option<Reader>> = Vec::new();
        let mut first: Option<(ShardHeader, PathBuf)> = None;
        for path in &files {
            let (reader, header) = Reader::open(path)?;
            match &first {
                None => {
                    if header.shard.count > 1 << 20 {
                        return Err(Error::Campaign(format!(
                            "shard file {}: {} shards is more than merge handles",
                            path.display(),
                            header.shard.count
                        )));
                    }
                    readers.resize_with(header.shard.count as usize, || None);
                    first = Some((header.clone(), path.clone()));
                }
                Some((h, p)) => {
                    if h.meta != header.meta || h.shard.count != header.shard.count {
                        return Err(Error::Campaign(format!(
                            "shard file {} is not from the same campaign as {} (scenario, its text, seed, runs, controllers, bound and shard count must agree)",
                            path.display(),
                            p.display()
                        )));
                    }
                }
            }
            match readers.get_mut(header.shard.index as usize) {
                Some(slot @ None) => *slot = Some(reader),
                Some(Some(other)) => {
                    return Err(Error::Campaign(format!(
                        "shard {}/{} appears twice: {} and {}",
                        header.shard.index,
                        header.shard.count,
                        other.path.display(),
                        path.display()
                    )));
                }
                None => {
                    return Err(Error::Campaign(format!(
                        "shard file {}: no such shard",
                        path.display()
                    )));
                }
            }
        }
        let Some((header, _)) = first else {
            return Err(Error::Campaign(
                "campaign-merge needs at least one shard directory".into(),
            ));
        };
        let count = header.shard.count;
        let missing: Vec<String> = readers
            .iter()
            .enumerate()
            .filter(|(_, r)| r.is_none())
            .map(|(k, _)| format!("{k}/{count}"))
            .collect();
        if !missing.is_empty() {
            return Err(Error::Campaign(format!(
                "missing shard(s) {} of the campaign (seed {}, {} runs, {count} shards): not merging fewer runs",
                missing.join(", "),
                header.meta.seed,
                header.meta.runs
            )));
        }
        Ok(Self {
            meta: header.meta,
            count,
            readers: readers.into_iter().flatten().collect(),
        })
    }

    /// The campaign.
    pub fn meta(&self) -> &CampaignMeta {
        &self.meta
    }

    /// Hands every record to `sink` in index order, checking each (see the module doc), then
    /// each file's trailer. When it fails, `sink` has seen some records: the caller discards what
    /// it built from them.
    pub fn records(
        mut self,
        sink: &mut dyn FnMut(&RunRecord) -> Result<(), Error>,
    ) -> Result<(), Error> {
        for index in 0..self.meta.runs {
            let k = (index % self.count) as usize;
            let Some(reader) = self.readers.get_mut(k) else {
                return Err(Error::Campaign(format!(
                    "shard {k}/{} is missing",
                    self.count
                )));
            };
            let record = reader.record(&self.meta, index)?;
            sink(&record)?;
        }
        for r in self.readers {
            r.finish()?;
        }
        Ok(())
    }
}
