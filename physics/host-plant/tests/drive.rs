//! Ball-screw drive model against closed forms: steady-state thrust k_t·i·2πη/lead, the current
//! loop's first-order time constant, the reflected inertia, the speed limit, the stroke end stops,
//! Coulomb stick, faults on bad commands, encoder quantisation.
use host_plant::drive::{CurrentStep, DriveAxis, DriveState, Encoder, end_stop};
use host_plant::{DriveCommands, Plant, PlantParams};
use std::f64::consts::PI;

fn reference_axis() -> (DriveAxis, PlantParams) {
    let params = PlantParams::reference();
    let p = DriveAxis::new(&params.drive, params.rcc.stroke_m, 60.0, 1.0);
    (p, params)
}

#[test]
fn steady_state_thrust_is_kt_i_2pi_eta_over_lead() {
    let (p, params) = reference_axis();
    let d = &params.drive;
    let mut s = DriveState::default();
    let cs = CurrentStep::new(p.tau, 1e-5);
    for duty in [1.0, 0.5, -0.25] {
        s.command(&p, duty, true);
        let mut f = 0.0;
        for _ in 0..2000 {
            // at rest mid-stroke, no friction spring (Coulomb acts only with motion/pre-slide)
            s.xi = 0.0;
            f = s.force(&p, &cs, 0.3, 0.0, 1e-5);
        }
        let i = duty * d.peak_torque_n_m / d.torque_constant_n_m_per_a;
        let expect = d.torque_constant_n_m_per_a * i * 2.0 * PI * d.efficiency / d.lead_m;
        assert!(
            (f - expect).abs() < 1e-9 * expect.abs().max(1.0),
            "duty {duty}: {f} vs {expect}"
        );
    }
    // the reference drive's peak thrust (spec §4: ≈ 2160 N)
    assert!(
        (p.peak_thrust() - 2160.0).abs() < 5.0,
        "{}",
        p.peak_thrust()
    );
}

#[test]
fn current_loop_is_first_order_with_its_time_constant() {
    let (p, _) = reference_axis();
    let mut s = DriveState::default();
    let dt = 1e-6;
    let cs = CurrentStep::new(p.tau, dt);
    s.command(&p, 1.0, true);
    let mut t = 0.0;
    let mut at_tau = 0.0;
    while t < 3.0 * p.tau {
        s.xi = 0.0;
        s.force(&p, &cs, 0.3, 0.0, dt);
        t += dt;
        if (t - p.tau).abs() < 0.5 * dt {
            at_tau = s.current;
        }
    }
    let expect = p.i_peak * (1.0 - (-1.0f64).exp());
    assert!(
        (at_tau - expect).abs() < 1e-3 * p.i_peak,
        "{at_tau} vs {expect}"
    );
    let expect3 = p.i_peak * (1.0 - (-3.0f64).exp());
    assert!((s.current - expect3).abs() < 1e-3 * p.i_peak);
}

#[test]
fn disable_zeroes_the_current_and_nan_latches_a_fault() {
    let (p, _) = reference_axis();
    let mut s = DriveState::default();
    let cs = CurrentStep::new(p.tau, 1e-4);
    s.command(&p, 0.8, true);
    for _ in 0..50 {
        s.force(&p, &cs, 0.3, 0.0, 1e-4);
    }
    assert!(s.current > 0.5 * p.i_peak);
    s.command(&p, 0.8, false);
    assert_eq!(s.current, 0.0);
    assert_eq!(s.i_cmd, 0.0);
    s.command(&p, f64::NAN, true);
    assert!(s.fault);
    assert_eq!(s.i_cmd, 0.0);
    s.command(&p, 0.5, true); // still latched
    assert!(s.fault && s.i_cmd == 0.0);
    s.command(&p, 0.5, false); // disabling clears it
    s.command(&p, 0.5, true);
    assert!(!s.fault && s.i_cmd > 0.0);
    // out-of-range duties saturate at the peak current
    s.command(&p, 7.0, true);
    assert_eq!(s.i_cmd, p.i_peak);
    s.command(&p, f64::NEG_INFINITY, true);
    assert!(s.fault);
}

#[test]
fn plant_reports_a_drive_fault_and_stays_finite_on_nan_commands() {
    let mut plant = Plant::new(&PlantParams::reference()).unwrap();
    let cmd = DriveCommands {
        rcc: [f64::NAN, 0.0, 0.0],
        rcc_enable: true,
        cpu: [0.0, f64::INFINITY, 0.0],
        cpu_enable: true,
    };
    for _ in 0..20 {
        plant.step(&cmd);
    }
    let s = plant.sensors();
    assert!(s.rcc_drive_fault && s.cpu_drive_fault);
    let o = plant.observe();
    assert!(
        o.peg_tip
            .iter()
            .chain(o.actuator_forces.iter())
            .all(|x| x.is_finite())
    );
}

#[test]
fn speed_limit_caps_the_axis_speed() {
    // full duty on a free axis of 60 kg: accelerates at ~36 m/s² until the velocity limiter
    // (4500 rpm · 5 mm = 0.375 m/s) stops the driving current.
    let (p, _) = reference_axis();
    let mut s = DriveState::default();
    let dt = 1e-4;
    let cs = CurrentStep::new(p.tau, dt);
    s.command(&p, 1.0, true);
    let (mut q, mut v) = (0.3, 0.0);
    let m = 60.0;
    let mut vmax = 0.0f64;
    for _ in 0..20000 {
        let f = s.force(&p, &cs, q, v, dt);
        v += f / m * dt;
        q += v * dt;
        vmax = vmax.max(v);
        if q > 0.45 {
            break;
        }
    }
    assert!((p.v_max - 0.375).abs() < 1e-12);
    assert!(vmax <= p.v_max * 1.001 && vmax > 0.9 * p.v_max, "{vmax}");
}

#[test]
fn end_stops_are_stiff_one_sided_and_finite() {
    let (p, _) = reference_axis();
    assert_eq!(end_stop(&p, 0.3, 1.0), 0.0);
    let x = 1e-4;
    assert!((end_stop(&p, p.stroke[1] + x, 0.0) + p.k_stop * x).abs() < 1e-9);
    assert!((end_stop(&p, p.stroke[0] - x, 0.0) - p.k_stop * x).abs() < 1e-9);
    // never pulls (leaving the stop fast)
    assert_eq!(end_stop(&p, p.stroke[1] + x, -100.0), 0.0);
    // a peak-thrust drive into the stop: bounded overtravel F/k, finite
    let mut s = DriveState::default();
    let dt = 1e-5;
    let cs = CurrentStep::new(p.tau, dt);
    s.command(&p, 1.0, true);
    let (mut q, mut v) = (p.stroke[1] - 0.01, 0.0);
    let mut qmax = q;
    for _ in 0..100000 {
        let f = s.force(&p, &cs, q, v, dt);
        v += f / 60.0 * dt;
        q += v * dt;
        qmax = qmax.max(q);
        assert!(q.is_finite() && v.is_finite());
    }
    let static_overtravel = p.peak_thrust() / p.k_stop;
    assert!(
        (q - p.stroke[1] - static_overtravel).abs() < 0.05 * static_overtravel,
        "{q}"
    );
    assert!(qmax - p.stroke[1] < 0.01, "overshoot {qmax}");
}

#[test]
fn coulomb_friction_holds_below_and_slides_above_its_level() {
    let (p, _) = reference_axis();
    let dt = 1e-4;
    for (load, slides) in [(0.8 * p.coulomb, false), (1.5 * p.coulomb, true)] {
        let mut s = DriveState::default();
        let (mut q, mut v) = (0.3, 0.0);
        for _ in 0..10000 {
            let f = s.friction(&p, v, dt) + load;
            v += f / 60.0 * dt;
            q += v * dt;
        }
        let moved = q - 0.3;
        if slides {
            assert!(moved > 1e-3, "load {load}: moved {moved}");
        } else {
            assert!(
                moved.abs() <= p.coulomb / p.k_fric * 1.01,
                "load {load}: crept {moved}"
            );
        }
    }
}

#[test]
fn reflected_inertia_of_the_reference_drive() {
    let params = PlantParams::reference();
    let g = 2.0 * PI / params.drive.lead_m;
    let m = DriveAxis::reflected_mass(&params.drive);
    assert!((m - (2.09e-5 + 1.5e-5) * g * g).abs() < 1e-9);
    // spec §4: the rotor alone reflects ≈ 33 kg
    assert!((2.09e-5 * g * g - 33.0).abs() < 0.1);
}

#[test]
fn encoder_counts_are_floor_of_travel_over_count_size() {
    let params = PlantParams::reference();
    let e = Encoder::new(&params.encoder, params.drive.lead_m, 0.25);
    let count = 0.005 / 16384.0;
    assert_eq!(e.counts(0.25), 0);
    assert_eq!(e.counts(0.25 + 0.5 * count), 0);
    assert_eq!(e.counts(0.25 + 1.5 * count), 1);
    assert_eq!(e.counts(0.25 - 0.5 * count), -1);
    assert_eq!(e.counts(0.25 + 1000.25 * count), 1000);
    assert_eq!(e.counts(f64::NAN), 0);
    assert_eq!(e.counts(1e9), i32::MAX);
    // the plant's 3-RCC limbs at p = (0, 0, 0.25): d = √(0.2² + 0.25²)
    let plant = Plant::new(&params).unwrap();
    let d = (0.2f64 * 0.2 + 0.25 * 0.25).sqrt();
    let s = plant.sensors();
    assert_eq!(s.rcc_counts, [((d - 0.25) / count).floor() as i32; 3]);
    assert_eq!(s.cpu_counts, [0; 3]);
}
