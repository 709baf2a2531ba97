//! safetensors reading/writing helpers with typed, named errors, and atomic file writes.

use std::collections::HashMap;
use std::fs::{self, File};
use std::io::Write;
use std::path::{Path, PathBuf};

use safetensors::tensor::{Dtype, TensorView};
use safetensors::SafeTensors;

use crate::error::CheckpointError;
use crate::mlp::MlpShape;

/// Bytes per f32 element.
const F32_BYTES: usize = 4;

/// Wraps an i/o error with its path.
pub(crate) fn io_err(path: &Path) -> impl FnOnce(std::io::Error) -> CheckpointError + '_ {
    move |source| CheckpointError::Io { path: path.to_path_buf(), source }
}

/// Writes `bytes` to `path` atomically: a temporary file in the same directory, fsync, rename,
/// then fsync of the directory.
pub(crate) fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), CheckpointError> {
    let dir = path.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let tmp = dir.join(format!(".{name}.tmp"));
    let mut file = File::create(&tmp).map_err(io_err(&tmp))?;
    file.write_all(bytes).map_err(io_err(&tmp))?;
    file.sync_all().map_err(io_err(&tmp))?;
    drop(file);
    fs::rename(&tmp, path).map_err(io_err(path))?;
    // Persist the rename itself; not every platform can open a directory, so failure is tolerated.
    if let Ok(d) = File::open(dir) {
        let _ = d.sync_all();
    }
    Ok(())
}

/// Tensors collected for one safetensors file.
#[derive(Default)]
pub(crate) struct TensorSet {
    entries: Vec<(String, Dtype, Vec<usize>, Vec<u8>)>,
}

impl TensorSet {
    /// Adds an f32 tensor.
    pub fn f32(&mut self, name: impl Into<String>, shape: Vec<usize>, data: &[f32]) {
        let bytes = data.iter().flat_map(|x| x.to_le_bytes()).collect();
        self.entries.push((name.into(), Dtype::F32, shape, bytes));
    }

    /// Adds a 1-D u8 tensor.
    pub fn u8(&mut self, name: impl Into<String>, data: &[u8]) {
        self.entries.push((name.into(), Dtype::U8, vec![data.len()], data.to_vec()));
    }

    /// Adds a flat MLP-layout vector as `{prefix}.layer{l}.weight` / `.bias` tensors.
    pub fn net(&mut self, prefix: &str, shape: &MlpShape, flat: &[f32]) {
        for l in 0..shape.n_layers() {
            let (i, o) = (shape.dims()[l], shape.dims()[l + 1]);
            self.f32(format!("{prefix}.layer{l}.weight"), vec![i, o], &flat[shape.weight_range(l)]);
            self.f32(format!("{prefix}.layer{l}.bias"), vec![o], &flat[shape.bias_range(l)]);
        }
    }

    /// Serialises all tensors with `metadata` into safetensors bytes.
    pub fn serialize(&self, metadata: HashMap<String, String>, path: &Path) -> Result<Vec<u8>, CheckpointError> {
        let views: Result<Vec<(String, TensorView<'_>)>, _> = self
            .entries
            .iter()
            .map(|(n, d, s, b)| TensorView::new(*d, s.clone(), b).map(|v| (n.clone(), v)))
            .collect();
        let corrupt = |e: safetensors::SafeTensorError| CheckpointError::Corrupt { path: path.to_path_buf(), reason: e.to_string() };
        safetensors::serialize(views.map_err(corrupt)?, &Some(metadata)).map_err(corrupt)
    }
}

/// A parsed safetensors file with typed accessors.
pub(crate) struct TensorReader<'a> {
    st: SafeTensors<'a>,
    metadata: HashMap<String, String>,
}

impl<'a> TensorReader<'a> {
    /// Parses `bytes` read from `path`.
    pub fn parse(bytes: &'a [u8], path: &Path) -> Result<Self, CheckpointError> {
        let corrupt = |e: safetensors::SafeTensorError| CheckpointError::Corrupt { path: path.to_path_buf(), reason: e.to_string() };
        let (_, meta) = SafeTensors::read_metadata(bytes).map_err(corrupt)?;
        let metadata = meta.metadata().clone().unwrap_or_default();
        let st = SafeTensors::deserialize(bytes).map_err(corrupt)?;
        Ok(TensorReader { st, metadata })
    }

    /// The string under `key` in the file's metadata.
    pub fn meta(&self, key: &str, path: &Path) -> Result<&str, CheckpointError> {
        self.metadata
            .get(key)
            .map(String::as_str)
            .ok_or_else(|| CheckpointError::Corrupt { path: path.to_path_buf(), reason: format!("metadata key `{key}` missing") })
    }

    /// The raw bytes of `name` after checking dtype and shape.
    fn raw(&self, name: &str, dtype: Dtype, shape: &[usize]) -> Result<&'a [u8], CheckpointError> {
        let view = self.st.tensor(name).map_err(|_| CheckpointError::MissingTensor { name: name.to_string() })?;
        if view.dtype() != dtype {
            return Err(CheckpointError::DtypeMismatch { name: name.to_string(), expected: format!("{dtype:?}"), got: format!("{:?}", view.dtype()) });
        }
        if view.shape() != shape {
            return Err(CheckpointError::ShapeMismatch { name: name.to_string(), expected: shape.to_vec(), got: view.shape().to_vec() });
        }
        Ok(view.data())
    }

    /// Reads an f32 tensor of the given shape into `dst` (whose length is the shape's product).
    pub fn f32_into(&self, name: &str, shape: &[usize], dst: &mut [f32]) -> Result<(), CheckpointError> {
        let data = self.raw(name, Dtype::F32, shape)?;
        for (d, chunk) in dst.iter_mut().zip(data.chunks_exact(F32_BYTES)) {
            *d = f32::from_le_bytes([chunk[0], chunk[1], chunk[2], chunk[3]]);
        }
        Ok(())
    }

    /// Reads a 1-D u8 tensor of exactly `N` bytes.
    pub fn u8_array<const N: usize>(&self, name: &str) -> Result<[u8; N], CheckpointError> {
        let data = self.raw(name, Dtype::U8, &[N])?;
        let mut out = [0u8; N];
        out.copy_from_slice(data);
        Ok(out)
    }

    /// Reads `{prefix}.layer{l}.weight` / `.bias` tensors into a flat MLP-layout vector.
    pub fn net_into(&self, prefix: &str, shape: &MlpShape, flat: &mut [f32]) -> Result<(), CheckpointError> {
        for l in 0..shape.n_layers() {
            let (i, o) = (shape.dims()[l], shape.dims()[l + 1]);
            self.f32_into(&format!("{prefix}.layer{l}.weight"), &[i, o], &mut flat[shape.weight_range(l)])?;
            self.f32_into(&format!("{prefix}.layer{l}.bias"), &[o], &mut flat[shape.bias_range(l)])?;
        }
        Ok(())
    }
}

/// Reads a whole file.
pub(crate) fn read_file(path: &Path) -> Result<Vec<u8>, CheckpointError> {
    fs::read(path).map_err(io_err(path))
}

/// Parses JSON metadata, mapping errors to [`CheckpointError::Corrupt`].
pub(crate) fn parse_json<T: serde::de::DeserializeOwned>(text: &str, path: &Path) -> Result<T, CheckpointError> {
    serde_json::from_str(text).map_err(|e| CheckpointError::Corrupt { path: PathBuf::from(path), reason: format!("bad metadata: {e}") })
}
