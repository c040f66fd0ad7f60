//! `braver monte-carlo --out runs.parquet`: the runs table ([`braver_sim::monte_carlo::runs_table`]) as one
//! Parquet row group, written with the `parquet` crate's column writers (no Arrow, no
//! compression codecs: the default features are off to keep its build small).

use braver_sim::monte_carlo::RunResult;
use braver_sim::monte_carlo::runs_table::{Column, table};
use parquet::basic::{LogicalType, Repetition, Type as PhysicalType};
use parquet::data_type::{BoolType, ByteArray, ByteArrayType, DoubleType, Int64Type};
use parquet::file::properties::WriterProperties;
use parquet::file::writer::SerializedFileWriter;
use parquet::schema::types::Type;
use std::path::Path;
use std::sync::Arc;

/// Writes `runs` to `path` as Parquet: index and seed as unsigned 64-bit integers, outcome and
/// reason as UTF-8 strings, success as a boolean, everything else as doubles, every column
/// required.
pub fn write(path: &Path, runs: &[RunResult]) -> anyhow::Result<()> {
    let columns = table(runs);
    let mut fields = Vec::with_capacity(columns.len());
    for (name, column) in &columns {
        let field = match column {
            Column::UInt(_) => Type::primitive_type_builder(name, PhysicalType::INT64)
                .with_logical_type(Some(LogicalType::Integer {
                    bit_width: 64,
                    is_signed: false,
                })),
            Column::Float(_) => Type::primitive_type_builder(name, PhysicalType::DOUBLE),
            Column::Text(_) => Type::primitive_type_builder(name, PhysicalType::BYTE_ARRAY)
                .with_logical_type(Some(LogicalType::String)),
            Column::Bool(_) => Type::primitive_type_builder(name, PhysicalType::BOOLEAN),
        };
        fields.push(Arc::new(
            field.with_repetition(Repetition::REQUIRED).build()?,
        ));
    }
    let schema = Arc::new(
        Type::group_type_builder("runs")
            .with_fields(fields)
            .build()?,
    );
    let file = std::fs::File::create(path)?;
    let mut writer = SerializedFileWriter::new(
        std::io::BufWriter::new(file),
        schema,
        Arc::new(WriterProperties::builder().build()),
    )?;
    let mut group = writer.next_row_group()?;
    for (name, column) in &columns {
        let mut out = group
            .next_column()?
            .ok_or_else(|| anyhow::anyhow!("the schema has no column {name}"))?;
        match column {
            // Stored as INT64 bits with the unsigned logical type, as Parquet keeps a u64.
            Column::UInt(v) => {
                let bits: Vec<i64> = v.iter().map(|&x| x as i64).collect();
                out.typed::<Int64Type>().write_batch(&bits, None, None)?;
            }
            Column::Float(v) => {
                out.typed::<DoubleType>().write_batch(v, None, None)?;
            }
            Column::Text(v) => {
                let bytes: Vec<ByteArray> = v.iter().map(|s| ByteArray::from(s.as_str())).collect();
                out.typed::<ByteArrayType>()
                    .write_batch(&bytes, None, None)?;
            }
            Column::Bool(v) => {
                out.typed::<BoolType>().write_batch(v, None, None)?;
            }
        }
        out.close()?;
    }
    group.close()?;
    writer.close()?;
    Ok(())
}
