//! Criterion benches: every fused kernel variant on its own (one thread, no tiles, no
//! ghosts) at the three sizes of `lbrmt bench`, and the full step (boundaries, tiles and
//! threads included) as `Simulation::run` takes it.
//!
//! `cargo bench -- fused` runs the kernels, `cargo bench -- step` the full steps,
//! `cargo bench -- stress` the neo-Hookean face stress at each lane width.
//! Throughput is reported in node updates per second (elements/s = LUPS).

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
#[path = "../src/bin/lbrmt/bench_cases.rs"]
mod bench_cases;

use bench_cases::{FsiCase, bench_config};
use lbrmt::{Boundaries, Level, Simulation, Specialisation, Variant};
use lbrmt_kernels::d2q9::{CX, CY, Q, W};
use lbrmt_kernels::fused::{Moments, Row, fused_row, store_fence};
use lbrmt_kernels::reference::{Force, Relaxation};
use std::time::Duration;

const SIZES: [(usize, usize); 3] = [(300, 100), (1024, 1024), (4096, 4096)];

/// Rows of `nx` nodes with a halo of 2 on every side, the stride padded to a multiple
/// of 8 doubles: the lattice's layout (its alignment of each array aside).
#[derive(Clone, Copy)]
struct Shape {
    nx: usize,
    ny: usize,
    stride: usize,
}

impl Shape {
    const HALO: usize = 2;

    fn new(nx: usize, ny: usize) -> Self {
        let stride = (nx + 2 * Self::HALO).next_multiple_of(8);
        Shape { nx, ny, stride }
    }

    fn len(&self) -> usize {
        (self.ny + 2 * Self::HALO) * self.stride
    }

    fn idx(&self, i: isize, j: isize) -> usize {
        let h = Self::HALO as isize;
        ((j + h) * self.stride as isize + i + h) as usize
    }

    fn row(&self, j: isize) -> std::ops::Range<usize> {
        let start = self.idx(0, j);
        start..start + self.nx
    }
}

/// Two population buffers and the per-node arrays of an `nx × ny` grid, laid out as the
/// lattice lays them out (same shape and stride; separate allocations suffice here).
struct Arrays {
    shape: Shape,
    src: Vec<Vec<f64>>,
    dst: Vec<Vec<f64>>,
    fields: [Vec<f64>; 5],
    labels: Vec<u8>,
}

impl Arrays {
    fn new(nx: usize, ny: usize) -> Self {
        let shape = Shape::new(nx, ny);
        let n = shape.len();
        Arrays {
            shape,
            src: (0..Q).map(|q| vec![W[q]; n]).collect(),
            dst: (0..Q).map(|_| vec![0.0; n]).collect(),
            fields: std::array::from_fn(|_| vec![1e-7; n]),
            labels: vec![0; n],
        }
    }

    /// One sweep of the fused kernel over every row, then the buffers swap.
    fn sweep(&mut self, kernel: Variant) {
        let Some((width, stores, specialisation)) = kernel.fused_parts() else {
            unreachable!("only fused variants are swept");
        };
        let s = self.shape;
        let omega = [1.0 / 0.8];
        let [rho, ux, uy, fx, fy] = &mut self.fields;
        for j in 0..s.ny as isize {
            let row = s.row(j);
            let src: [&[f64]; Q] = std::array::from_fn(|q| {
                let start = s.idx(-CX[q] as isize, j - CY[q] as isize);
                &self.src[q][start..start + s.nx]
            });
            let mut dst_it = self.dst.iter_mut();
            let dst: [&mut [f64]; Q] =
                std::array::from_fn(|_| &mut dst_it.next().unwrap()[row.clone()]);
            let (force, relaxation) = match specialisation {
                Specialisation::Uniform => (
                    Force::Uniform { fx: 1e-7, fy: 0.0 },
                    Relaxation::Uniform(omega[0]),
                ),
                Specialisation::Field => (
                    Force::Field {
                        fx: &fx[row.clone()],
                        fy: &fy[row.clone()],
                    },
                    Relaxation::ByLabel {
                        labels: &self.labels[row.clone()],
                        omega: &omega,
                    },
                ),
            };
            let out = Row {
                src,
                dst,
                moments: Some(Moments {
                    rho: &mut rho[row.clone()],
                    ux: &mut ux[row.clone()],
                    uy: &mut uy[row],
                }),
            };
            fused_row(Level::detected(), width, stores, out, force, relaxation);
        }
        store_fence();
        std::mem::swap(&mut self.src, &mut self.dst);
    }
}

fn samples(nx: usize, ny: usize) -> (usize, Duration) {
    if nx * ny > 4_000_000 {
        (10, Duration::from_secs(8))
    } else {
        (20, Duration::from_secs(3))
    }
}

fn fused_kernels(c: &mut Criterion) {
    let mut group = c.benchmark_group("fused");
    for (nx, ny) in SIZES {
        let (n, time) = samples(nx, ny);
        group.sample_size(n).measurement_time(time);
        group.throughput(Throughput::Elements((nx * ny) as u64));
        let mut arrays = Arrays::new(nx, ny);
        for kernel in Variant::fused() {
            group.bench_function(BenchmarkId::new(kernel.name(), format!("{nx}x{ny}")), |b| {
                b.iter(|| arrays.sweep(kernel))
            });
        }
    }
    group.finish();
}

fn full_step(c: &mut Criterion) {
    let mut group = c.benchmark_group("step");
    for (nx, ny) in SIZES {
        let (n, time) = samples(nx, ny);
        group.sample_size(n).measurement_time(time);
        group.throughput(Throughput::Elements((nx * ny) as u64));
        for threads in [1, 2] {
            // The default kernel, in a channel (walls top and bottom, periodic x).
            let auto = Variant::fused().next().expect("a fused variant");
            let mut config = bench_config(auto, nx, ny, threads, true);
            config.kernel = None;
            config.boundaries = Boundaries::channel();
            let mut sim = Simulation::new(config).expect("bench case");
            let id = BenchmarkId::new(
                format!("{}/{threads}-threads", sim.kernel()),
                format!("{nx}x{ny}"),
            );
            // Timed as `run(iters)`: the workers spin through a run, while each lone
            // `step()` has to wake them (see `Simulation::step`).
            group.bench_function(id, |b| {
                b.iter_custom(|iters| {
                    let start = std::time::Instant::now();
                    sim.run(iters);
                    start.elapsed()
                })
            });
        }
    }
    group.finish();
}

/// The full coupled step of the `lbrmt bench --fsi` cases: `cargo bench -- fsi`.
fn coupled_step(c: &mut Criterion) {
    let mut group = c.benchmark_group("fsi");
    group
        .sample_size(20)
        .measurement_time(Duration::from_secs(5));
    for case in FsiCase::ALL {
        for threads in [1, 2] {
            let mut sim = Simulation::new(case.config(true, threads, true)).expect("bench case");
            sim.run(200); // past the start, so that the body deforms
            group.throughput(Throughput::Elements((sim.nx() * sim.ny()) as u64));
            let id = BenchmarkId::new(case.name(), format!("{threads}-threads"));
            group.bench_function(id, |b| {
                b.iter_custom(|iters| {
                    let start = std::time::Instant::now();
                    sim.run(iters);
                    start.elapsed()
                })
            });
            assert!(sim.failure().is_none(), "{:?}", sim.failure());
        }
    }
    group.finish();
}

/// The face stress of 4 096 faces (a window's row or two per call in a step) with
/// moderate random deformations, per lane width: elements/s = faces per second.
fn stress_lanes(c: &mut Criterion) {
    use lbrmt_kernels::fused::Width;
    use lbrmt_kernels::stress::{Material, stress_faces};
    let n = 4096;
    let mut state = 0x9e37_79b9_7f4a_7c15_u64;
    let grad: [Vec<f64>; 4] = std::array::from_fn(|_| {
        (0..n)
            .map(|_| {
                state ^= state << 13;
                state ^= state >> 7;
                state ^= state << 17;
                0.2 * ((state % 2001) as f64 / 1000.0 - 1.0)
            })
            .collect()
    });
    let mut out: [Vec<f64>; 3] = std::array::from_fn(|_| vec![0.0; n]);
    let material = Material {
        shear_modulus: 1e-3,
        bulk_modulus: 3e-3,
    };
    let mut group = c.benchmark_group("stress");
    group.throughput(Throughput::Elements(n as u64));
    for (name, width) in [
        ("scalar", Width::Scalar),
        ("f64x4", Width::X4),
        ("f64x8", Width::X8),
    ] {
        group.bench_function(name, |b| {
            b.iter(|| {
                let [o0, o1, o2] = &mut out;
                stress_faces(
                    Level::detected(),
                    width,
                    [&grad[0], &grad[1], &grad[2], &grad[3]],
                    [o0, o1, o2],
                    material,
                );
            })
        });
    }
    group.finish();
}

criterion_group!(
    benches,
    fused_kernels,
    full_step,
    coupled_step,
    stress_lanes
);
criterion_main!(benches);
