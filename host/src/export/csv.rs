//! CSV of every propagation step: `t,x,y,depth,heading,speed,lat,lon,label,dfa_state`,
//! label being area names joined by `;`; lat/lon empty when the plan has no origin.

use std::fmt::Write;

use super::{PlanFile, deg8};
use crate::geo::LocalFrame;
use crate::geo::Origin;

pub fn to_csv(plan: &PlanFile) -> String {
    let frame = plan.origin.map(|o| {
        LocalFrame::new(&Origin {
            lat: o.lat,
            lon: o.lon,
        })
    });
    let mut s = String::from("t,x,y,depth,heading,speed,lat,lon,label,dfa_state\n");
    for st in &plan.states {
        let (lat, lon) = match &frame {
            Some(f) => {
                let (la, lo) = f.to_geo(st.x, st.y);
                (deg8(la).to_string(), deg8(lo).to_string())
            }
            None => (String::new(), String::new()),
        };
        let _ = writeln!(
            s,
            "{},{:.3},{:.3},{:.3},{:.2},{:.3},{lat},{lon},{},{}",
            st.t,
            st.x,
            st.y,
            st.depth,
            st.heading,
            st.speed,
            st.label.join(";"),
            st.dfa_state
        );
    }
    s
}
