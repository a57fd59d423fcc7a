//! The simulated device through the hardware-abstraction layer.

use haptex_device::hal::{DeviceState, Hal, SimulatedPlant, axis_reading, axis_scale};
use haptex_device::sim::{DeviceError, SimConfig, SimulatedDevice};
use haptex_device::{DeviceParams, HumanParams};

fn dev() -> SimulatedDevice {
    SimulatedDevice::new(
        DeviceParams::TABLE1,
        HumanParams::TABLE1.stiffest(),
        SimConfig::default(),
        7,
    )
    .expect("device")
}

#[test]
fn hal_readings_equal_the_direct_ones() {
    let (mut a, mut b) = (dev(), dev());
    assert_eq!((b.arms(), b.joints()), (1, 1));
    assert_eq!(axis_scale(&b, 0, 0).expect("scale"), a.scale());
    for k in 0..3000 {
        let cmd = 2.0 * (k as f64 * 0.01).sin();
        let ra = a.read().expect("read");
        let rb = axis_reading(&mut b, 0, 0, 0).expect("hal read");
        assert_eq!(ra.t_s.to_bits(), rb.t_s.to_bits());
        assert_eq!(ra.encoder_counts, rb.encoder_counts);
        assert_eq!(ra.force_adc, rb.force_adc);
        assert_eq!(ra.force_n.to_bits(), rb.force_n.to_bits());
        let j = b.joint(0, 0).expect("joint");
        assert_eq!(j.position_m, ra.encoder_counts as f64 * j.m_per_count);
        let f = b.force(0).expect("force");
        assert_eq!((f.force_n[1], f.force_n[2]), (0.0, 0.0));
        a.write(cmd).expect("write");
        b.command(0, 0, cmd).expect("command");
        a.advance(|t| 0.05 * t.sin());
        b.advance_with(|t| 0.05 * t.sin());
        assert_eq!(a.state(), SimulatedDevice::state(&b));
    }
    assert_eq!(a.true_finger_force().to_bits(), b.true_force().to_bits());
}

#[test]
fn emergency_stop_zeroes_the_command_and_latches() {
    let mut d = dev();
    assert_eq!(Hal::state(&d), DeviceState::Enabled);
    for _ in 0..5 {
        d.command(0, 0, 3.0).expect("command");
        d.advance_with(|_| 0.0);
    }
    assert_eq!(d.applied_force(), 3.0);
    d.emergency_stop();
    assert_eq!(d.applied_force(), 0.0);
    assert_eq!(Hal::state(&d), DeviceState::EmergencyStop);
    for _ in 0..5 {
        let e = d.command(0, 0, 3.0).expect_err("refused while stopped");
        assert_eq!(e, DeviceError::NotEnabled(DeviceState::EmergencyStop));
        d.advance_with(|_| 0.0);
        assert_eq!(d.applied_force(), 0.0, "latched");
    }
    d.enable().expect("enable");
    d.command(0, 0, 1.0).expect("command after enable");
    d.advance_with(|_| 0.0);
    d.command(0, 0, 1.0).expect("command after enable");
    d.advance_with(|_| 0.0);
    assert_eq!(d.applied_force(), 1.0);
    d.disable();
    d.advance_with(|_| 0.0);
    assert_eq!(d.applied_force(), 0.0);
    assert!(d.command(1, 0, 0.0).is_err(), "no second arm");
}

#[test]
fn clocks_tick() {
    use haptex_device::hal::{Clock, VirtualClock, WallClock};
    let mut c = VirtualClock::new(1e-3);
    for _ in 0..1000 {
        c.wait_tick();
    }
    assert_eq!(c.ticks(), 1000);
    assert_eq!(c.now_s(), 1000.0 * 1e-3);
    let mut w = WallClock::new(std::time::Duration::from_millis(1));
    let t = (0..3).map(|_| w.wait_tick()).fold(0.0, f64::max);
    assert!(t >= 0.003, "{t}");
}

fn is_send<T: Send>() {}

#[test]
fn the_simulated_device_is_send() {
    is_send::<SimulatedDevice>();
}
