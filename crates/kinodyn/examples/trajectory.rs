//! The report's 4-5-6-7 trajectory on the SCARA: 100001 samples over 1 s,
//! written as CSV to a temporary file; prints how long each step took.
//! Run with `cargo run --release --example trajectory`.
use kinodyn::io::{read_trajectory_csv, write_trajectory_csv};
use kinodyn::trajectory::{
    JointTrajectory, PolynomialProfile, PolynomialTrajectory, sample, sample_into,
};
use std::f64::consts::{FRAC_PI_3, FRAC_PI_6};
use std::time::Instant;

fn main() -> kinodyn::Result<()> {
    let model = kinodyn::library::scara();
    let q_end = [0.5, FRAC_PI_3, -FRAC_PI_6, -0.05];
    let traj = PolynomialTrajectory::new(PolynomialProfile::Septic4567, &[0.0; 4], &q_end, 1.0)?;
    let t0 = Instant::now();
    let mut samples = sample(&traj, 100_001)?;
    let t_sample = t0.elapsed();
    let t0 = Instant::now();
    sample_into(&traj, &mut samples)?;
    let t_resample = t0.elapsed();
    let t0 = Instant::now();
    let mut mem: Vec<u8> = Vec::new();
    kinodyn::io::trajectory_csv::write_trajectory_csv_to(&samples, &model, &mut mem, "<memory>")?;
    let t_format = t0.elapsed();
    let path = std::env::temp_dir().join(format!("kinodyn-example-{}.csv", std::process::id()));
    let t0 = Instant::now();
    write_trajectory_csv(&samples, &model, &path, true)?;
    let t_write = t0.elapsed();
    let bytes = std::fs::metadata(&path).map(|m| m.len()).unwrap_or(0);
    let t0 = Instant::now();
    let back = read_trajectory_csv(&path, &model)?;
    let t_read = t0.elapsed();
    let _ = std::fs::remove_file(&path);
    assert_eq!(back, samples);
    #[allow(clippy::print_stdout)]
    {
        println!(
            "{} samples over {} s: sample {:.2?}, sample_into {:.2?}, format CSV in memory {:.2?}, write CSV file {:.2?} ({:.1} MB), read CSV {:.2?}; round trip exact",
            samples.len(),
            samples.duration(),
            t_sample,
            t_resample,
            t_format,
            t_write,
            bytes as f64 / 1e6,
            t_read
        );
    }
    Ok(())
}
