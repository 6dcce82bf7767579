//! Mesh files: reading STL and 3MF, writing STL.

pub mod read;
pub mod stl;

pub use read::load_mesh;
