//! The explicit integrators and the driver's step loop allocate nothing after warm-up.

use pmol_integrators::explicit::{ExplicitMethod, ExplicitStepper};
use pmol_integrators::leapfrog::Leapfrog;
use pmol_integrators::modified_euler::ModifiedEuler;
use pmol_integrators::modified_euler_reuse::ModifiedEulerReuse;
use pmol_integrators::rk4::Rk4;
use pmol_integrators::test_problems::LinearSystem;
use pmol_integrators::{run, Method, RunConfig, SemiDiscreteSystem, StableStep, StepControl};

/// Counted per thread: nothing here starts a thread, and the harness's main thread allocates
/// when it first waits for the result, which can fall inside a measured window (stop 18).
#[path = "../../tests/support/counting_allocator.rs"]
mod counting_allocator;
use counting_allocator::{thread_allocations as allocations, Counting};

#[global_allocator]
static GLOBAL: Counting = Counting;

/// x' = −x with a CFL-style estimate, large enough to make any per-step allocation visible.
struct Decay;
impl SemiDiscreteSystem for Decay {
    fn len(&self) -> usize {
        1000
    }
    fn rhs(&mut self, _t: f64, x: &[f64], dxdt: &mut [f64]) {
        for (d, v) in dxdt.iter_mut().zip(x) {
            *d = -v;
        }
    }
    fn stable_step(&mut self, _t: f64, _x: &[f64]) -> Option<StableStep> {
        Some(StableStep {
            dt: 0.01,
            limited_by: "cfl",
        })
    }
}

/// One test function, as the shared allocator asks.
#[test]
fn no_allocation_after_warm_up() {
    explicit_steps_do_not_allocate_after_warm_up();
    the_driver_loop_allocates_a_bounded_amount_independent_of_steps();
}

fn explicit_steps_do_not_allocate_after_warm_up() {
    let oscillator = LinearSystem::oscillator(1.0);
    let mut steppers = [
        ExplicitMethod::ModifiedEuler(ModifiedEuler::default()),
        ExplicitMethod::ModifiedEulerReuse(ModifiedEulerReuse::default()),
        ExplicitMethod::Rk4(Rk4::default()),
        ExplicitMethod::Leapfrog(Leapfrog::new(oscillator.partition.clone().unwrap())),
    ];
    let mut system = LinearSystem::oscillator(1.0);
    for s in &mut steppers {
        let mut x = vec![1.0, 0.0];
        s.step(&mut system, 0.0, 0.01, &mut x);
        let before = allocations();
        for k in 1..1000 {
            s.step(&mut system, k as f64 * 0.01, 0.01, &mut x);
        }
        assert_eq!(allocations() - before, 0);
    }
}

fn the_driver_loop_allocates_a_bounded_amount_independent_of_steps() {
    // The allocations of a whole run (buffers, statistics) must not grow with the step count.
    let count = |t_end: f64| {
        let mut x = vec![1.0; 1000];
        let cfg = RunConfig::new(Method::Rk4, StepControl::Cfl { courant: 1.0 }, 0.0, t_end);
        let before = allocations();
        let stats = run(&mut Decay, &mut x, &cfg, &mut ()).unwrap();
        (allocations() - before, stats.steps)
    };
    let (short, short_steps) = count(1.0);
    let (long, long_steps) = count(10.0);
    assert_eq!((short_steps, long_steps), (100, 1000));
    assert_eq!(short, long, "allocations grew with the number of steps");
}
