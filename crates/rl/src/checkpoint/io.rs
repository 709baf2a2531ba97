//! safetensors reading/writing helpers with typed, named errors, and atomic file writes.

use std::collections::HashMap;
use std::fs::{self, File};
use std::io::Write;
use std::path::{Path, PathBuf};

use std::borrow::Cow;

use safetensors::tensor::{Dtype, View};
use safetensors::{SafeTensorError, SafeTensors};

use crate::error::CheckpointError;
use crate::mlp::MlpShape;

/// Bytes per f32 element.
const F32_BYTES: usize = 4;

/// Wraps an i/o error with its path.
pub(crate) fn io_err(path: &Path) -> impl FnOnce(std::io::Error) -> CheckpointError + '_ {
    move |source| CheckpointError::Io { path: path.to_path_buf(), source }
}

/// Writes `bytes` to `path` atomically (see [`atomic_with`]).
pub(crate) fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), CheckpointError> {
    atomic_with(path, |tmp| {
        let mut file = File::create(tmp).map_err(io_err(tmp))?;
        file.write_all(bytes).map_err(io_err(tmp))
    })
}

/// Atomic replacement of `path`: `write` fills a temporary file in the same directory, which is then
/// fsynced and renamed over `path`, followed by an fsync of the directory.
fn atomic_with(path: &Path, write: impl FnOnce(&Path) -> Result<(), CheckpointError>) -> Result<(), CheckpointError> {
    let dir = path.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let tmp = dir.join(format!(".{name}.tmp"));
    write(&tmp)?;
    File::options().write(true).open(&tmp).and_then(|f| f.sync_all()).map_err(io_err(&tmp))?;
    fs::rename(&tmp, path).map_err(io_err(path))?;
    // Persist the rename itself; not every platform can open a directory, so failure is tolerated.
    if let Ok(d) = File::open(dir) {
        let _ = d.sync_all();
    }
    Ok(())
}

/// Tensor contents: borrowed f32 data (written without an extra copy) or owned bytes.
enum TensorData<'a> {
    F32(&'a [f32]),
    Bytes(Vec<u8>),
}

/// One tensor to be written.
struct Entry<'a> {
    dtype: Dtype,
    shape: Vec<usize>,
    data: TensorData<'a>,
}

impl Entry<'_> {
    fn bytes(&self) -> Cow<'_, [u8]> {
        match &self.data {
            TensorData::Bytes(b) => Cow::Borrowed(b),
            TensorData::F32(v) => f32_bytes(v),
        }
    }
}

impl View for &Entry<'_> {
    fn dtype(&self) -> Dtype {
        self.dtype
    }

    fn shape(&self) -> &[usize] {
        &self.shape
    }

    fn data(&self) -> Cow<'_, [u8]> {
        self.bytes()
    }

    fn data_len(&self) -> usize {
        match &self.data {
            TensorData::Bytes(b) => b.len(),
            TensorData::F32(v) => v.len() * F32_BYTES,
        }
    }
}

/// Little-endian bytes of an f32 slice (borrowed on little-endian targets).
fn f32_bytes(v: &[f32]) -> Cow<'_, [u8]> {
    #[cfg(target_endian = "little")]
    {
        // SAFETY: f32 has no padding and u8 has alignment 1; the byte view covers exactly the slice's
        // memory and lives as long as the borrow of `v`.
        Cow::Borrowed(unsafe { std::slice::from_raw_parts(v.as_ptr().cast::<u8>(), std::mem::size_of_val(v)) })
    }
    #[cfg(not(target_endian = "little"))]
    {
        Cow::Owned(v.iter().flat_map(|x| x.to_le_bytes()).collect())
    }
}

/// Tensors collected for one safetensors file, borrowing the f32 data they write.
#[derive(Default)]
pub(crate) struct TensorSet<'a> {
    entries: Vec<(String, Entry<'a>)>,
}

impl<'a> TensorSet<'a> {
    /// Adds an f32 tensor.
    pub fn f32(&mut self, name: impl Into<String>, shape: Vec<usize>, data: &'a [f32]) {
        self.entries.push((name.into(), Entry { dtype: Dtype::F32, shape, data: TensorData::F32(data) }));
    }

    /// Adds a 1-D u8 tensor.
    pub fn u8(&mut self, name: impl Into<String>, data: &[u8]) {
        let entry = Entry { dtype: Dtype::U8, shape: vec![data.len()], data: TensorData::Bytes(data.to_vec()) };
        self.entries.push((name.into(), entry));
    }

    /// Adds a flat MLP-layout vector as `{prefix}.layer{l}.weight` / `.bias` tensors.
    pub fn net(&mut self, prefix: &str, shape: &MlpShape, flat: &'a [f32]) {
        for l in 0..shape.n_layers() {
            let (i, o) = (shape.dims()[l], shape.dims()[l + 1]);
            self.f32(format!("{prefix}.layer{l}.weight"), vec![i, o], &flat[shape.weight_range(l)]);
            self.f32(format!("{prefix}.layer{l}.bias"), vec![o], &flat[shape.bias_range(l)]);
        }
    }

    /// Streams all tensors into `path` atomically, with one metadata entry: `meta_json` (a JSON object) under
    /// `meta_key`, with the tensors' content hash added as its [`CONTENT_HASH_FIELD`].
    pub fn write_atomic(&self, meta_key: &str, meta_json: &str, path: &Path) -> Result<(), CheckpointError> {
        let mut sorted: Vec<(&str, Cow<'_, [u8]>)> = self.entries.iter().map(|(n, e)| (n.as_str(), e.bytes())).collect();
        sorted.sort_by(|a, b| a.0.cmp(b.0));
        let hash = content_hash(sorted.iter().map(|(n, d)| (*n, &**d)));
        let bad_meta = |reason: String| CheckpointError::Corrupt { path: path.to_path_buf(), reason };
        let mut meta: serde_json::Map<String, serde_json::Value> = serde_json::from_str(meta_json).map_err(|e| bad_meta(format!("metadata is not a JSON object: {e}")))?;
        meta.insert(CONTENT_HASH_FIELD.into(), serde_json::Value::String(hash));
        let metadata = HashMap::from([(meta_key.to_string(), serde_json::Value::Object(meta).to_string())]);
        atomic_with(path, |tmp| {
            let views = self.entries.iter().map(|(n, e)| (n.as_str(), e));
            safetensors::serialize_to_file(views, &Some(metadata), tmp).map_err(|e| match e {
                SafeTensorError::IoError(source) => CheckpointError::Io { path: tmp.to_path_buf(), source },
                other => CheckpointError::Corrupt { path: path.to_path_buf(), reason: other.to_string() },
            })
        })
    }
}

/// Field of a file's metadata JSON holding the SHA-256 (hex) of every tensor's name and bytes, in name
/// order: a name, a 0 byte, then the little-endian data. Checked at load, so that damaged weights are
/// refused instead of acting silently wrong.
pub const CONTENT_HASH_FIELD: &str = "content_sha256";

fn content_hash<'b>(tensors: impl Iterator<Item = (&'b str, &'b [u8])>) -> String {
    use sha2::{Digest, Sha256};
    let mut h = Sha256::new();
    for (name, data) in tensors {
        h.update(name.as_bytes());
        h.update([0u8]);
        h.update(data);
    }
    h.finalize().iter().map(|b| format!("{b:02x}")).collect()
}

/// A parsed safetensors file with typed accessors.
pub(crate) struct TensorReader<'a> {
    st: SafeTensors<'a>,
    metadata: HashMap<String, String>,
}

impl<'a> TensorReader<'a> {
    /// Parses `bytes` read from `path` and checks the content hash recorded in its `meta_key` metadata.
    pub fn parse(bytes: &'a [u8], path: &Path, meta_key: &str) -> Result<Self, CheckpointError> {
        let corrupt = |e: safetensors::SafeTensorError| CheckpointError::Corrupt { path: path.to_path_buf(), reason: e.to_string() };
        let (_, meta) = SafeTensors::read_metadata(bytes).map_err(corrupt)?;
        let metadata = meta.metadata().clone().unwrap_or_default();
        let st = SafeTensors::deserialize(bytes).map_err(corrupt)?;
        let stored = metadata
            .get(meta_key)
            .and_then(|m| serde_json::from_str::<serde_json::Value>(m).ok())
            .and_then(|m| m.get(CONTENT_HASH_FIELD).and_then(|h| h.as_str()).map(str::to_string));
        let Some(stored) = stored else {
            return Err(CheckpointError::Corrupt { path: path.to_path_buf(), reason: format!("no content hash (`{meta_key}.{CONTENT_HASH_FIELD}`) in its metadata") });
        };
        let mut tensors = st.tensors();
        tensors.sort_by(|a, b| a.0.cmp(&b.0));
        if content_hash(tensors.iter().map(|(n, v)| (n.as_str(), v.data()))) != stored {
            return Err(CheckpointError::Corrupt { path: path.to_path_buf(), reason: "the weights do not match the content hash written with them (the file was damaged or edited)".into() });
        }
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
            for (name, dims, range) in [(format!("{prefix}.layer{l}.weight"), vec![i, o], shape.weight_range(l)), (format!("{prefix}.layer{l}.bias"), vec![o], shape.bias_range(l))] {
                self.f32_into(&name, &dims, &mut flat[range.clone()])?;
                if !flat[range].iter().all(|v| v.is_finite()) {
                    return Err(CheckpointError::NonFinite { name });
                }
            }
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
