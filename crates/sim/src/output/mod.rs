//! Output files: streamed where they grow with the run, written into a staging directory that
//! replaces the output only when complete ([`dir`]), removed when a signal stops the command
//! ([`interrupt`]).

pub mod dir;
pub mod interrupt;

use std::fs::{self, File};
use std::io::{self, BufWriter, Write};
use std::path::Path;

use sac_adapt::FuzzyLaw;

use crate::Error;
use crate::campaign::summary::{CampaignSummary, SummaryBuilder, runs_csv_header, runs_csv_lines};
use crate::campaign::{CampaignMeta, RunRecord};
use crate::log::{CsvRows, Layout, Row};
use crate::run::{RowSink, Run, metrics_json};

/// A controller's CSV log, streamed to disk row by row (header [`Layout::header`]).
#[derive(Debug)]
pub struct CsvLog(CsvRows<BufWriter<File>>);

impl CsvLog {
    /// Creates the file and writes the header of rows shaped as `layout`.
    pub fn create(path: &Path, layout: &Layout) -> Result<Self, Error> {
        let file = File::create(path).map_err(|e| Error::io("cannot write", path, e))?;
        let name = path.display().to_string();
        CsvRows::new(BufWriter::with_capacity(1 << 16, file), layout, &name).map(Self)
    }

    /// Flushes everything to disk.
    pub fn finish(self) -> Result<(), Error> {
        self.0.finish().map(drop)
    }
}

impl RowSink for CsvLog {
    fn push(&mut self, row: &Row) -> Result<(), Error> {
        self.0.push(row)
    }

    /// The run stops when a signal is caught ([`interrupt`]).
    fn poll(&mut self) -> Result<(), Error> {
        interrupt::check()
    }
}

/// `metrics.json` ([`metrics_json`]).
pub fn write_metrics(path: &Path, runs: &[Run], faulted: bool) -> io::Result<()> {
    fs::write(path, metrics_json(runs, faulted)?)
}

/// Points of `fuzzy-curves.csv`: the normalized input from −1.25 to 1.25.
pub const FUZZY_CURVE_POINTS: usize = 1001;

/// `fuzzy-curves.csv` (`input,exact,table`): the normalized fuzzy system's output against its
/// normalized input, exact and from the table, at [`FUZZY_CURVE_POINTS`] evenly spaced inputs.
pub fn write_fuzzy_curves<const N: usize, const P: usize>(
    path: &Path,
    fuzzy: &FuzzyLaw<f64, N, P>,
) -> io::Result<()> {
    let mut w = csv::Writer::from_path(path)?;
    w.write_record(["input", "exact", "table"])?;
    for i in 0..FUZZY_CURVE_POINTS {
        let x = -1.25 + 2.5 * i as f64 / (FUZZY_CURVE_POINTS - 1) as f64;
        let (exact, table) = (fuzzy.fls().exact(x), fuzzy.table().eval(x));
        w.write_record([x.to_string(), exact.to_string(), table.to_string()])?;
    }
    w.flush()
}

/// The files of a whole campaign, fed record by record in index order: `runs.csv` streamed,
/// then `campaign.json` and the figure `campaign-errors.png/.svg` at the end.
#[derive(Debug)]
pub struct CampaignFiles {
    meta: CampaignMeta,
    runs_csv: BufWriter<File>,
    summary: SummaryBuilder,
}

impl CampaignFiles {
    /// Starts `runs.csv` in `dir`.
    pub fn create(dir: &Path, meta: &CampaignMeta) -> Result<Self, Error> {
        let path = dir.join("runs.csv");
        let io = |e: io::Error| Error::io("cannot write", &path, e);
        let mut runs_csv = BufWriter::with_capacity(1 << 16, File::create(&path).map_err(io)?);
        writeln!(runs_csv, "{}", runs_csv_header(meta)).map_err(io)?;
        Ok(Self {
            meta: meta.clone(),
            runs_csv,
            summary: SummaryBuilder::new(meta),
        })
    }

    /// Adds one run.
    pub fn push(&mut self, record: &RunRecord) -> Result<(), Error> {
        self.summary.push(record);
        self.runs_csv
            .write_all(runs_csv_lines(&self.meta, record).as_bytes())
            .map_err(|e| Error::io("cannot write", "runs.csv", e))
    }

    /// Finishes `runs.csv` and writes `campaign.json` and the figure into `dir`.
    pub fn finish(mut self, dir: &Path) -> Result<CampaignSummary, Error> {
        self.runs_csv
            .flush()
            .map_err(|e| Error::io("cannot write", "runs.csv", e))?;
        let meta = self.meta.clone();
        let (summary, curves) = self.summary.finish();
        let mut text =
            serde_json::to_string_pretty(&summary).map_err(|e| Error::write("campaign.json", e))?;
        text.push('\n');
        fs::write(dir.join("campaign.json"), text)
            .map_err(|e| Error::io("cannot write", "campaign.json", e))?;
        crate::plot::write_campaign_figure(dir, &meta, &curves)?;
        Ok(summary)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_log_that_cannot_be_created_is_an_io_error_on_its_path() {
        let path = std::env::temp_dir()
            .join(format!("sac-no-such-dir-{}", std::process::id()))
            .join("dsac.csv");
        let e = CsvLog::create(&path, &Layout::paper()).unwrap_err();
        match &e {
            Error::Io {
                action,
                path: p,
                source,
            } => {
                assert_eq!((*action, p), ("cannot write", &path));
                assert_eq!(source.kind(), io::ErrorKind::NotFound);
            }
            other => panic!("{other:?}"),
        }
        assert!(
            e.to_string()
                .starts_with(&format!("cannot write {}: ", path.display())),
            "{e}"
        );
        assert!(std::error::Error::source(&e).is_some_and(|s| s.is::<io::Error>()));
    }
}
