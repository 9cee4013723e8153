//! Writing and reading the table of a sweep: CSV always, Parquet with the `parquet` feature.
//! Every file is written to a temporary name in its directory and renamed into place.

use super::error::SweepError;
use super::row::{Cell, Kind, Layout, Row};
use std::path::Path;

/// Writes `bytes` to `path` atomically ([`aiauv_sim::atomic::write_atomic`]).
pub(crate) fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), SweepError> {
    Ok(aiauv_sim::atomic::write_atomic(path, bytes)?)
}

/// A number as text that reads back to the same bits (shortest round-trip form; exponent
/// for very large and small magnitudes).
pub(crate) fn number(v: f64) -> String {
    format!("{v:?}")
}

/// The table as CSV: a header, then one line per row; a missing value is an empty field.
pub fn csv_bytes(layout: &Layout, rows: &[Row]) -> Vec<u8> {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(layout.columns.iter().map(|c| c.name.as_str()))
        .expect("writing to memory");
    for r in rows {
        w.write_record(r.0.iter().map(|c| match c {
            Cell::U(u) => u.to_string(),
            Cell::F(f) => f.map(number).unwrap_or_default(),
            Cell::B(b) => b.map(|b| b.to_string()).unwrap_or_default(),
            Cell::T(t) => t.clone().unwrap_or_default(),
        }))
        .expect("writing to memory");
    }
    w.into_inner().expect("writing to memory")
}

/// Keys of the metadata every Parquet table of a sweep carries.
pub mod meta {
    /// The study hash.
    pub const HASH: &str = "aiauv.study_hash";
    /// The study file's text.
    pub const STUDY: &str = "aiauv.study";
    /// The resolved base scenario (TOML).
    pub const BASE: &str = "aiauv.base";
    /// `i/N` of a shard, `all` for a complete table.
    pub const SHARD: &str = "aiauv.shard";
}

/// A Parquet table read back: its metadata and rows.
#[derive(Debug, Clone)]
pub struct ReadTable {
    /// Key–value metadata.
    pub meta: Vec<(String, String)>,
    /// Column names and types.
    pub columns: Vec<(String, Kind)>,
    /// Rows.
    pub rows: Vec<Row>,
}

impl ReadTable {
    /// A metadata value.
    pub fn get(&self, key: &str) -> Option<&str> {
        self.meta
            .iter()
            .find(|(k, _)| k == key)
            .map(|(_, v)| v.as_str())
    }
}

#[cfg(feature = "parquet")]
mod pq {
    use super::*;
    use arrow_array::{
        Array, ArrayRef, BooleanArray, Float64Array, RecordBatch, StringArray, UInt64Array,
    };
    use arrow_schema::{DataType, Field, Schema};
    use parquet::arrow::ArrowWriter;
    use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
    use parquet::file::metadata::KeyValue;
    use parquet::file::properties::WriterProperties;
    use std::sync::Arc;

    fn err(path: &Path, e: impl std::fmt::Display) -> SweepError {
        SweepError::Table {
            path: path.to_path_buf(),
            message: e.to_string(),
        }
    }

    fn data_type(k: Kind) -> DataType {
        match k {
            Kind::U64 => DataType::UInt64,
            Kind::F64 => DataType::Float64,
            Kind::Bool => DataType::Boolean,
            Kind::Text => DataType::Utf8,
        }
    }

    /// The table as Parquet bytes, one row group, no compression.
    pub fn parquet_bytes(
        layout: &Layout,
        rows: &[Row],
        meta: &[(&str, &str)],
    ) -> Result<Vec<u8>, String> {
        let schema = Arc::new(Schema::new(
            layout
                .columns
                .iter()
                .map(|c| Field::new(&c.name, data_type(c.kind), c.kind != Kind::U64))
                .collect::<Vec<_>>(),
        ));
        let arrays: Vec<ArrayRef> = layout
            .columns
            .iter()
            .enumerate()
            .map(|(j, c)| -> ArrayRef {
                let cells = rows.iter().map(|r| &r.0[j]);
                match c.kind {
                    Kind::U64 => Arc::new(UInt64Array::from_iter_values(
                        cells.map(|x| x.number().unwrap_or(0.0) as u64),
                    )),
                    Kind::F64 => Arc::new(cells.map(Cell::number).collect::<Float64Array>()),
                    Kind::Bool => Arc::new(cells.map(Cell::flag).collect::<BooleanArray>()),
                    Kind::Text => Arc::new(cells.map(Cell::text).collect::<StringArray>()),
                }
            })
            .collect();
        let batch = RecordBatch::try_new(schema.clone(), arrays).map_err(|e| e.to_string())?;
        let props = WriterProperties::builder()
            .set_key_value_metadata(Some(
                meta.iter()
                    .map(|(k, v)| KeyValue::new(k.to_string(), v.to_string()))
                    .collect(),
            ))
            .build();
        let mut out = Vec::new();
        let mut w =
            ArrowWriter::try_new(&mut out, schema, Some(props)).map_err(|e| e.to_string())?;
        w.write(&batch).map_err(|e| e.to_string())?;
        w.close().map_err(|e| e.to_string())?;
        Ok(out)
    }

    /// Reads a table written by [`parquet_bytes`].
    pub fn read_parquet(path: &Path) -> Result<ReadTable, SweepError> {
        let file = std::fs::File::open(path).map_err(SweepError::io(path))?;
        let b = ParquetRecordBatchReaderBuilder::try_new(file).map_err(|e| err(path, e))?;
        let meta = b
            .metadata()
            .file_metadata()
            .key_value_metadata()
            .map(|kv| {
                kv.iter()
                    .map(|k| (k.key.clone(), k.value.clone().unwrap_or_default()))
                    .collect()
            })
            .unwrap_or_default();
        let columns: Vec<(String, Kind)> = b
            .schema()
            .fields()
            .iter()
            .map(|f| {
                let k = match f.data_type() {
                    DataType::UInt64 => Ok(Kind::U64),
                    DataType::Float64 => Ok(Kind::F64),
                    DataType::Boolean => Ok(Kind::Bool),
                    DataType::Utf8 => Ok(Kind::Text),
                    other => Err(err(path, format!("column {} has type {other}", f.name()))),
                };
                k.map(|k| (f.name().clone(), k))
            })
            .collect::<Result<_, _>>()?;
        let mut rows = Vec::new();
        for batch in b.build().map_err(|e| err(path, e))? {
            let batch = batch.map_err(|e| err(path, e))?;
            let mut block: Vec<Row> = (0..batch.num_rows()).map(|_| Row(Vec::new())).collect();
            for (j, (name, kind)) in columns.iter().enumerate() {
                let a = batch.column(j);
                let bad = || err(path, format!("column {name} is not of its declared type"));
                match kind {
                    Kind::U64 => {
                        let a = a.as_any().downcast_ref::<UInt64Array>().ok_or_else(bad)?;
                        for (r, row) in block.iter_mut().enumerate() {
                            row.0.push(Cell::U(a.value(r)));
                        }
                    }
                    Kind::F64 => {
                        let a = a.as_any().downcast_ref::<Float64Array>().ok_or_else(bad)?;
                        for (r, row) in block.iter_mut().enumerate() {
                            row.0.push(Cell::F(a.is_valid(r).then(|| a.value(r))));
                        }
                    }
                    Kind::Bool => {
                        let a = a.as_any().downcast_ref::<BooleanArray>().ok_or_else(bad)?;
                        for (r, row) in block.iter_mut().enumerate() {
                            row.0.push(Cell::B(a.is_valid(r).then(|| a.value(r))));
                        }
                    }
                    Kind::Text => {
                        let a = a.as_any().downcast_ref::<StringArray>().ok_or_else(bad)?;
                        for (r, row) in block.iter_mut().enumerate() {
                            row.0
                                .push(Cell::T(a.is_valid(r).then(|| a.value(r).to_string())));
                        }
                    }
                }
            }
            rows.extend(block);
        }
        Ok(ReadTable {
            meta,
            columns,
            rows,
        })
    }
}

/// Whether this build writes and reads Parquet.
pub const PARQUET: bool = cfg!(feature = "parquet");

/// Writes the table as Parquet at `path` (atomically), with `meta`.
///
/// # Errors
/// [`SweepError::NoParquet`] without the feature; [`SweepError::Table`], [`SweepError::Io`].
pub fn write_parquet(
    path: &Path,
    layout: &Layout,
    rows: &[Row],
    meta: &[(&str, &str)],
) -> Result<(), SweepError> {
    #[cfg(feature = "parquet")]
    {
        let bytes = pq::parquet_bytes(layout, rows, meta).map_err(|message| SweepError::Table {
            path: path.to_path_buf(),
            message,
        })?;
        write_atomic(path, &bytes)
    }
    #[cfg(not(feature = "parquet"))]
    {
        let _ = (path, layout, rows, meta);
        Err(SweepError::NoParquet {
            what: "a Parquet table",
        })
    }
}

/// Reads a Parquet table of a sweep.
///
/// # Errors
/// [`SweepError::NoParquet`] without the feature; [`SweepError::Table`], [`SweepError::Io`].
pub fn read_parquet(path: &Path) -> Result<ReadTable, SweepError> {
    #[cfg(feature = "parquet")]
    {
        pq::read_parquet(path)
    }
    #[cfg(not(feature = "parquet"))]
    {
        let _ = path;
        Err(SweepError::NoParquet {
            what: "reading a shard",
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A write whose rename fails (the target is a directory) leaves no temporary behind.
    #[test]
    fn a_failed_write_leaves_no_temporary() {
        let d = std::env::temp_dir().join(format!("aiauv-sweep-atomic-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        let target = d.join("runs.csv");
        std::fs::create_dir_all(target.join("inside")).unwrap();
        assert!(write_atomic(&target, b"x").is_err());
        let left: Vec<_> = std::fs::read_dir(&d)
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(left, vec![std::ffi::OsString::from("runs.csv")]);
        let _ = std::fs::remove_dir_all(&d);
    }
}
