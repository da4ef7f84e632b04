use butterfly_core::{FrameDrive, Outline, Params, Simulator};
use nalgebra::Vector4;
fn main() {
    let name = std::env::args().nth(1).unwrap();
    let cmd: f64 = std::env::args().nth(2).unwrap().parse().unwrap();
    let text = std::fs::read_to_string(format!("tests/data/{name}")).unwrap();
    let rows: Vec<Vec<f64>> = text
        .lines()
        .filter(|l| !l.starts_with('#') && !l.starts_with('t'))
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    let mut p = Params { frame_coulomb: 0.0, frame_drive: FrameDrive::Velocity, ..Params::default() };
    if let Ok(h) = std::env::var("H") {
        p.time_step = h.parse().unwrap();
    }
    p.friction_static = 10.0;
    p.friction_kinetic = 10.0;
    let mut worst = 0.0f64;
    let e0 = 0.0f64;
    let _ = e0;
    let mut sim = Simulator::new(p, Outline::butterfly(0.1095, 0.0405).unwrap()).unwrap();
    let r = &rows[0];
    sim.set_state(Vector4::new(r[1], r[2], r[3], r[4]), Vector4::new(r[5], r[6], r[7], r[8])).unwrap();
    println!("{:?} e={}", sim.modes(), sim.energy());
    let stride: usize = std::env::var("STRIDE").map(|s| s.parse().unwrap()).unwrap_or(1);
    let rows: Vec<Vec<f64>> = rows.into_iter().step_by(stride).collect();
    for (i, pair) in rows.windows(2).enumerate() {
        sim.step(cmd, pair[1][0] - pair[0][0]).unwrap();
        {
            let (q, _) = sim.state();
            for k in 0..4 {
                worst = worst.max((q[k] - pair[1][k + 1]).abs());
            }
        }
        if std::env::var("QUIET").is_err() && (i % 100 == 99 || i < 3) {
            let (q, v) = sim.state();
            let r = &pair[1];
            println!(
                "t={:.3} {:?} dq=[{:.2e} {:.2e} {:.2e} {:.2e}] dv=[{:.2e} {:.2e} {:.2e} {:.2e}] lam={:.4} E={:.12e}",
                r[0],
                sim.modes().contact,
                q[0] - r[1],
                q[1] - r[2],
                q[2] - r[3],
                q[3] - r[4],
                v[0] - r[5],
                v[1] - r[6],
                v[2] - r[7],
                v[3] - r[8],
                sim.normal_force(),
                sim.energy()
            );
        }
    }
    println!("worst {worst:.3e}");
}
