use pmol::euler::{IdealGas, Primitive};
use pmol::exact::riemann::RiemannProblem;
use pmol::flux::Flux;
use pmol::kernel::KernelKind;
use pmol::norms::error_norms;
use pmol::scheme::fvpm::{Boundary, FvpmConfig, FvpmScheme, Motion, TestFunction};
use pmol::scheme::Scheme;
use pmol_integrators::{run, Method, RunConfig, StepControl};

fn solve(n: usize, flux: Flux, motion: Motion, shape: TestFunction, eta: f64) -> Result<f64, String> {
    solve_r(n, flux, motion, shape, eta, pmol::reconstruction::Reconstruction::FirstOrder)
}
fn solve_r(n: usize, flux: Flux, motion: Motion, shape: TestFunction, eta: f64, rec: pmol::reconstruction::Reconstruction) -> Result<f64, String> {
    let mut config = FvpmConfig::new(n, 0.0, 1.0, Boundary::Transmissive, 1.4).unwrap();
    config.flux = flux;
    config.motion = motion;
    config.shape = shape;
    config.smoothing_factor = eta;
    config.reconstruction = rec;
    if let Ok(g) = std::env::var("GAUSS") { config.gauss_points = g.parse().unwrap(); }
    let mut scheme = FvpmScheme::new(config).map_err(|e| e.to_string())?;
    let l = Primitive { rho: 1.0, velocity: [0.0], p: 1.0 };
    let r = Primitive { rho: 0.125, velocity: [0.0], p: 0.1 };
    let mut x = scheme.initial_state(|x| if x < 0.5 { l } else { r }).unwrap();
    let cfg = RunConfig::new(Method::Rk4, StepControl::Cfl { courant: 0.5 }, 0.0, 0.2);
    run(&mut scheme, &mut x, &cfg, &mut ()).map_err(|e| e.to_string())?;
    let s = RiemannProblem::new(l, r, IdealGas::new(1.4)).solve().unwrap();
    let f = scheme.fields(&x);
    let exact: Vec<f64> = f.position.iter().map(|&x| s.sample((x - 0.5) / 0.2).rho).collect();
    let mut zones = [0.0; 4];
    for k in 0..f.position.len() {
        let x = f.position[k];
        let z = if x < 0.486 { 0 } else if x < 0.77 { 1 } else { 2 };
        zones[z] += f.volume[k] * (f.rho[k] - exact[k]).abs();
        zones[3] += f.volume[k];
    }
    if std::env::var("ZONES").is_ok() {
        println!("   zones rarefaction {:.3e} contact {:.3e} shock {:.3e}", zones[0] / zones[3], zones[1] / zones[3], zones[2] / zones[3]);
    }
    if let Ok(path) = std::env::var("DUMP") {
        let mut out = String::new();
        for k in 0..f.position.len() { out += &format!("{} {} {} {} {}\n", f.position[k], f.volume[k], f.rho[k], exact[k], f.velocity[k]); }
        std::fs::write(path, out).unwrap();
    }
    Ok(error_norms(&f.volume, &f.rho, &exact).unwrap().l1)
}

#[test]
#[ignore]
fn table() {
    let n: usize = std::env::var("N").map(|s| s.parse().unwrap()).unwrap_or(400);
    let etas: Vec<f64> = std::env::var("ETAS").unwrap_or("0.3 0.4 0.5 0.75 1.0 1.5".into()).split(' ').map(|s| s.parse().unwrap()).collect();
    let kernels: Vec<String> = std::env::var("KERNELS").unwrap_or("cubic_spline".into()).split(' ').map(|s| s.to_string()).collect();
    for k in &kernels {
        let shape = TestFunction::from_name(k).unwrap();
        for &eta in &etas {
            for (mname, motion) in [("fixed", Motion::Fixed), ("lagr", Motion::Lagrangian)] {
                for (fname, flux) in [("vl", Flux::VanLeer), ("hllc", Flux::Hllc)] {
                    let t = std::time::Instant::now();
                    let r = solve(n, flux, motion, shape, eta);
                    println!("{k} eta={eta} {mname} {fname}: {:?} ({:.1}s)", r, t.elapsed().as_secs_f64());
                }
            }
        }
    }
}

#[test]
#[ignore]
fn one() {
    let n: usize = std::env::var("N").map(|s| s.parse().unwrap()).unwrap_or(400);
    let eta: f64 = std::env::var("ETA").map(|s| s.parse().unwrap()).unwrap_or(1.0);
    let k = std::env::var("KERNEL").unwrap_or("cubic_spline".into());
    let motion = match std::env::var("MOTION").as_deref() { Ok("lagr") => Motion::Lagrangian, Ok("ale") => Motion::Ale { blend: 0.5 }, _ => Motion::Fixed };
    let flux = match std::env::var("FLUX").as_deref() { Ok("hllc") => Flux::Hllc, _ => Flux::VanLeer };
    let rec = match std::env::var("LIMITER").as_deref() { Ok(l) => pmol::reconstruction::Reconstruction::Muscl(pmol::reconstruction::Limiter::from_name(l).unwrap()), _ => pmol::reconstruction::Reconstruction::FirstOrder };
    let t = std::time::Instant::now();
    let r = solve_r(n, flux, motion, TestFunction::from_name(&k).unwrap(), eta, rec);
    println!("{k} eta={eta} n={n} {motion:?} {flux:?} {rec:?}: {:?} ({:.1}s)", r, t.elapsed().as_secs_f64());
}

#[path = "support/shock_tubes.rs"]
mod shock_tubes;

#[test]
#[ignore]
fn toro() {
    let eta: f64 = std::env::var("ETA").map(|s| s.parse().unwrap()).unwrap_or(1.0);
    let n: usize = std::env::var("N").map(|s| s.parse().unwrap()).unwrap_or(200);
    for (k, tube) in shock_tubes::toro_tests().iter().enumerate() {
        for flux in [Flux::Hllc, Flux::VanLeer] {
            for motion in [Motion::Fixed, Motion::Lagrangian] {
                let mut config = FvpmConfig::new(n, 0.0, 1.0, Boundary::Transmissive, 1.4).unwrap();
                config.flux = flux;
                config.motion = motion;
                config.smoothing_factor = eta;
                let mut scheme = FvpmScheme::new(config).unwrap();
                let (l, r, x0) = (tube.left, tube.right, tube.x0);
                let mut x = scheme.initial_state(|x| if x < x0 { l } else { r }).unwrap();
                let cfg = RunConfig::new(Method::Rk4, StepControl::Cfl { courant: 0.5 }, 0.0, tube.t_end);
                let t = std::time::Instant::now();
                let res = run(&mut scheme, &mut x, &cfg, &mut ());
                println!("toro {} {flux:?} {motion:?}: {:?} ends {:?} ({:.1}s)", k + 1, res.map(|s| s.steps).map_err(|e| e.to_string()), scheme.domain_ends(&x), t.elapsed().as_secs_f64());
            }
        }
    }
}
