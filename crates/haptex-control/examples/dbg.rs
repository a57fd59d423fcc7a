use haptex_control::design::*;
use haptex_device::*;
use std::time::Instant;
fn main() {
    let o = DesignOptions::default();
    let t = Instant::now();
    let r = ranked_filter_search(&DeviceParams::TABLE1, &HumanParams::TABLE1, &o).unwrap();
    println!("rank {:?}", t.elapsed());
    let t = Instant::now();
    let _d = design_with_search(&DeviceParams::TABLE1, &HumanParams::TABLE1, &o, DesignKind::Paper, r.clone()).unwrap();
    println!("paper {:?}", t.elapsed());
    let t = Instant::now();
    let _d = design_with_search(&DeviceParams::TABLE1, &HumanParams::TABLE1, &o, DesignKind::Auto, r).unwrap();
    println!("auto {:?}", t.elapsed());
}
