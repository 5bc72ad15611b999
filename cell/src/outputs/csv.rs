//! The trajectory as CSV, one row per tick (SI units; angles in rad).

use crate::recorder::TickRecord;
use std::fmt::Write as _;

/// Column names, in order.
pub const HEADER: &str = "tick,time_s,err_x_m,err_y_m,dist_z_m,tilt_rad,depth_m,peg_height_m,contact,penetration_m,fx_n,fy_n,fz_n,mx_nm,my_nm,mz_nm,rcc_f1_n,rcc_f2_n,rcc_f3_n,cpu_f1_n,cpu_f2_n,cpu_f3_n,rcc_duty1,rcc_duty2,rcc_duty3,rcc_enable,cpu_duty1,cpu_duty2,cpu_duty3,cpu_enable,rcc_cmd_arrived,cpu_cmd_arrived,rcc_state,rcc_phase,rcc_fault,cpu_state,cpu_phase,cpu_fault,rcc_activation,cpu_activation";

/// The CSV text.
pub fn trajectory(ticks: &[TickRecord], period_us: u32) -> String {
    let mut s = String::with_capacity(ticks.len() * 400 + HEADER.len() + 1);
    s.push_str(HEADER);
    s.push('\n');
    for t in ticks {
        let p = &t.plant;
        let _ = write!(
            s,
            "{},{:.6},{:e},{:e},{:e},{:e},{:e},{:e},{},{:e}",
            t.tick,
            f64::from(t.tick + 1) * f64::from(period_us) * 1e-6,
            p.tip_task[0],
            p.tip_task[1],
            p.tip_task[2],
            p.tilt_rad,
            p.depth_m,
            p.peg_height_m,
            p.contact.label(),
            p.penetration_m
        );
        for v in p
            .wrench_task
            .iter()
            .chain(&p.rcc_forces)
            .chain(&p.cpu_forces)
        {
            let _ = write!(s, ",{v:e}");
        }
        for v in &t.cmd.rcc {
            let _ = write!(s, ",{v:e}");
        }
        let _ = write!(s, ",{}", u8::from(t.cmd.rcc_enable));
        for v in &t.cmd.cpu {
            let _ = write!(s, ",{v:e}");
        }
        let _ = write!(
            s,
            ",{},{},{},{:?},{:?},{:?},{:?},{:?},{:?},{},{}",
            u8::from(t.cmd.cpu_enable),
            u8::from(t.arrived[0]),
            u8::from(t.arrived[1]),
            t.rcc.state,
            t.rcc.phase,
            t.rcc.fault,
            t.cpu.state,
            t.cpu.phase,
            t.cpu.fault,
            t.rcc_tel.activation,
            t.cpu_tel.activation
        );
        s.push('\n');
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plant_model::PlantSample;
    use crate::recorder::TelemetryView;
    use crate::timeline::AgentView;
    use host_plant::DriveCommands;

    #[test]
    fn every_row_has_as_many_fields_as_the_header() {
        let rec = TickRecord {
            tick: 4,
            plant: PlantSample::default(),
            cmd: DriveCommands::default(),
            arrived: [true, false],
            rcc: AgentView::default(),
            cpu: AgentView::default(),
            rcc_tel: TelemetryView::default(),
            cpu_tel: TelemetryView::default(),
        };
        let text = trajectory(&[rec, rec], 1000);
        let n = HEADER.split(',').count();
        for line in text.lines() {
            assert_eq!(line.split(',').count(), n, "{line}");
        }
        assert!(text.lines().nth(1).unwrap().starts_with("4,0.005000,"));
    }
}
