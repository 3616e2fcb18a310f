//! Placeholder: being written.
use std::path::Path;

#[derive(Debug, thiserror::Error)]
#[error("todo")]
pub struct ObjError;

pub fn load_obj(_path: &Path) -> Result<super::Mesh, ObjError> {
    Err(ObjError)
}
