//! The STL reader (binary and ASCII) on arbitrary bytes: Ok or Err, never a
//! panic. An accepted mesh has finite vertices and triangles that index
//! them; the closedness check and the mass properties then return Ok or Err.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(mesh) = kinodyn::geometry::read_stl_bytes(data, "fuzz.stl", 0.001) {
        let n = mesh.vertices.len();
        assert!(
            mesh.vertices
                .iter()
                .all(|v| v.iter().all(|c| c.is_finite()))
        );
        assert!(mesh.triangles.iter().flatten().all(|&i| (i as usize) < n));
        if kinodyn::geometry::check_closed(&mesh).is_ok() {
            let _ = kinodyn::geometry::mass_properties(&mesh, 1000.0);
        }
    }
});
