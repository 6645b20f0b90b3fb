//! The hot paths never allocate: the kinematics and dynamics kernels run under a counting global
//! allocator, which must see zero allocations after `Data::new`.
//!
//! This is its own test binary because the global allocator is per binary.

#![allow(clippy::unwrap_used, missing_docs, unsafe_code)]

use nalgebra::Matrix6xX;
use nullspace::kinematics::{self, ReferenceFrame};
use nullspace::model::description::CoordinatesDescription;
use nullspace::{Data, builtin};
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

struct Counting;

static COUNTING: AtomicBool = AtomicBool::new(false);
static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

// SAFETY: forwards to the system allocator, only counting calls.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if COUNTING.load(Ordering::SeqCst) {
            ALLOCATIONS.fetch_add(1, Ordering::SeqCst);
        }
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        if COUNTING.load(Ordering::SeqCst) {
            ALLOCATIONS.fetch_add(1, Ordering::SeqCst);
        }
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// panda with its mimic finger (a non-identity coordinate map), ur5 (identity map), the 3R
/// robot in absolute angles (a square non-identity map).
fn models() -> Vec<nullspace::Model> {
    let mut absolute = builtin::description("planar3r-absolute").unwrap();
    absolute.description.coordinates = Some(CoordinatesDescription::absolute());
    vec![
        builtin::load("panda").unwrap(),
        builtin::load("ur5").unwrap(),
        absolute.build().unwrap(),
    ]
}

/// The tests of this binary run one at a time: the counter is global, so another test
/// allocating on its own thread would be counted.
static SERIAL: std::sync::Mutex<()> = std::sync::Mutex::new(());

fn count<F: FnMut()>(mut f: F) -> usize {
    ALLOCATIONS.store(0, Ordering::SeqCst);
    COUNTING.store(true, Ordering::SeqCst);
    f();
    COUNTING.store(false, Ordering::SeqCst);
    ALLOCATIONS.load(Ordering::SeqCst)
}

#[test]
fn kinematics_kernels_do_not_allocate() {
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    for model in models() {
        let mut data = Data::new(&model);
        let mut j = Matrix6xX::zeros(model.nv());
        let q: Vec<f64> = (0..model.nq()).map(|i| 0.1 * i as f64 + 0.2).collect();
        let v: Vec<f64> = (0..model.nv()).map(|i| 0.3 - 0.05 * i as f64).collect();
        let frame = model
            .frame_id(&model.frames().last().unwrap().name.clone())
            .unwrap();
        let n = count(|| {
            for _ in 0..10 {
                kinematics::forward_kinematics(&model, &mut data, &q).unwrap();
                kinematics::update_frame_placements(&model, &mut data);
                kinematics::compute_joint_jacobians(&model, &mut data, &q).unwrap();
                for rf in [
                    ReferenceFrame::World,
                    ReferenceFrame::Local,
                    ReferenceFrame::LocalWorldAligned,
                ] {
                    kinematics::frame_jacobian(&model, &mut data, frame, rf, &mut j).unwrap();
                }
                kinematics::point_jacobian(
                    &model,
                    &mut data,
                    frame,
                    &nalgebra::Vector3::new(0.1, 0.0, 0.0),
                    ReferenceFrame::LocalWorldAligned,
                    &mut j,
                )
                .unwrap();
                kinematics::compute_velocities_and_drift(&model, &mut data, &q, &v).unwrap();
                std::hint::black_box(kinematics::frame_drift(&model, &data, frame).unwrap());
                std::hint::black_box(kinematics::frame_velocity(&model, &data, frame).unwrap());
            }
        });
        assert_eq!(
            n,
            0,
            "{}: {n} allocations in the kinematics kernels",
            model.name()
        );
        // and the counter works: an allocation is seen
        assert!(count(|| drop(std::hint::black_box(vec![1u8; 16]))) > 0);
    }
}

#[test]
fn dynamics_kernels_do_not_allocate() {
    use nullspace::dynamics;
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    // aba and minverse take the Cholesky path on panda and the absolute 3R robot, the
    // recursive one on ur5
    for model in models() {
        let mut data = Data::new(&model);
        let q: Vec<f64> = (0..model.nq()).map(|i| 0.1 * i as f64 + 0.2).collect();
        let v: Vec<f64> = (0..model.nv()).map(|i| 0.3 - 0.05 * i as f64).collect();
        let a: Vec<f64> = (0..model.nv()).map(|i| 0.2 * i as f64 - 0.4).collect();
        let n = count(|| {
            for _ in 0..10 {
                std::hint::black_box(dynamics::rnea(&model, &mut data, &q, &v, &a).unwrap());
                std::hint::black_box(dynamics::crba(&model, &mut data, &q).unwrap());
                std::hint::black_box(
                    dynamics::nonlinear_effects(&model, &mut data, &q, &v).unwrap(),
                );
                std::hint::black_box(dynamics::gravity_torque(&model, &mut data, &q).unwrap());
                std::hint::black_box(dynamics::coriolis_matrix(&model, &mut data, &q, &v).unwrap());
                std::hint::black_box(dynamics::aba(&model, &mut data, &q, &v, &a).unwrap());
                std::hint::black_box(
                    dynamics::forward_dynamics_with_friction(&model, &mut data, &q, &v, &a)
                        .unwrap(),
                );
                std::hint::black_box(dynamics::minverse(&model, &mut data, &q).unwrap());
                std::hint::black_box(dynamics::friction_torque(&model, &mut data, &v).unwrap());
                std::hint::black_box(dynamics::kinetic_energy(&model, &mut data, &q, &v).unwrap());
                std::hint::black_box(dynamics::potential_energy(&model, &mut data, &q).unwrap());
            }
        });
        assert_eq!(
            n,
            0,
            "{}: {n} allocations in the dynamics kernels",
            model.name()
        );
    }
}
