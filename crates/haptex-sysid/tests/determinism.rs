//! The same seed gives bit-identical identified parameters.

use haptex_device::sim::SimConfig;
use haptex_device::users::population;
use haptex_device::{DeviceParams, HumanParams};
use haptex_sysid::fit::{Identified, Param};
use haptex_sysid::log::Experiment;
use haptex_sysid::pipeline::{identify_logs, simulate_sets};

fn bits(p: &Param) -> [u64; 2] {
    [p.estimate.to_bits(), p.std_error.to_bits()]
}

fn all_bits(id: &Identified) -> Vec<u64> {
    let d = &id.device;
    let mut v: Vec<u64> = [
        &d.k_t, &d.c_m, &d.c_g, &d.m_m, &d.m_g, &id.s_g_hz, &id.s_r_hz,
    ]
    .into_iter()
    .flat_map(bits)
    .collect();
    for u in &id.users {
        v.extend([&u.k_u, &u.c_u, &u.m_u].into_iter().flat_map(bits));
    }
    v.extend(id.initial_guess.iter().map(|x| x.to_bits()));
    v
}

fn identify_once(seed: u64) -> Identified {
    let dev = DeviceParams::TABLE1;
    let users = population(&HumanParams::TABLE1, 3, seed);
    let exp = Experiment::paper(1e-3);
    let logs = simulate_sets(dev, &users, SimConfig::default(), &exp, seed, None).expect("sim");
    identify_logs(&logs, &dev, (2.0, 150.0)).expect("fit").0
}

#[test]
fn same_seed_same_bits() {
    let a = identify_once(11);
    let b = identify_once(11);
    assert_eq!(all_bits(&a), all_bits(&b));
    let c = identify_once(12);
    assert_ne!(all_bits(&a), all_bits(&c), "the seed matters");
}
