//! The pin map and the board's peripherals as the agents' [`BoardIo`].
//!
//! | signal                 | pin   | NUCLEO header       | peripheral            |
//! |------------------------|-------|---------------------|-----------------------|
//! | CAN RX / TX            | PA11 / PA12 | CN10-14 / CN10-12 | FDCAN1 (AF9)      |
//! | drive 1/2/3 PWM        | PA8 / PA9 / PA10 | D7 / D8 / D2 | TIM1 CH1/CH2/CH3 (AF6), 20 kHz |
//! | drive 1/2/3 direction  | PB0 / PB1 / PB2 | A3 / CN10-24 / CN10-22 | GPIO out |
//! | drive 1/2/3 enable     | PC6 / PC7 / PC8 | CN10-4 / D9 / CN10-2 | GPIO out (low at reset) |
//! | drive 1/2/3 nFAULT     | PC9 / PC10 / PC11 | CN10-1 / CN7-1 / CN7-2 | GPIO in, pull-up, active low |
//! | encoder 1 A / B        | PA0 / PA1 | A0 / A1   | TIM2 CH1/CH2 (AF1)    |
//! | encoder 2 A / B        | PA6 / PA7 | D12 / D11 | TIM3 CH1/CH2 (AF2)    |
//! | encoder 3 A / B        | PB6 / PB7 | D10 / CN7-21 | TIM4 CH1/CH2 (AF2) |
//!
//! Kept free: PA2/PA3 (the ST-LINK's virtual COM port), PA5 (LD2), PA13/PA14 (SWD), PB3 (SWO),
//! PC13 (B1), PF0/PF1 (the HSE crystal). The header positions are from the NUCLEO-64 user
//! manual's pinout and have not been checked on a board; the compiler checks each pin's
//! alternate function against the part (embassy's `TimerPin`/`RxPin` bounds).

use crate::encoder::QeiEncoder;
use crate::fdcan::{self, FdcanPort, RX_BUF, TX_BUF};
use agent_core::board::{ActiveLow, BoardIo, Drive, TickClock, TickSampler};
use embassy_stm32::can::{CanConfigurator, RxFdBuf, TxFdBuf};
use embassy_stm32::gpio::{Input, Level, Output, OutputType, Pull, Speed};
use embassy_stm32::peripherals::{FDCAN1, TIM1, TIM2, TIM3, TIM4};
use embassy_stm32::time::khz;
use embassy_stm32::timer::low_level::CountingMode;
use embassy_stm32::timer::qei::{self, Qei};
use embassy_stm32::timer::simple_pwm::{PwmPin, SimplePwm, SimplePwmChannel};
use embassy_stm32::{Peripherals, bind_interrupts, can};
use static_cell::StaticCell;

bind_interrupts!(struct Irqs {
    FDCAN1_IT0 => can::IT0InterruptHandler<FDCAN1>;
    FDCAN1_IT1 => can::IT1InterruptHandler<FDCAN1>;
});

/// PWM frequency of the drives' current command.
pub const PWM_KHZ: u32 = 20;

/// One drive: a TIM1 channel, direction and enable outputs, an active-low fault input.
pub type NucleoDrive = Drive<
    SimplePwmChannel<'static, TIM1>,
    Output<'static>,
    Output<'static>,
    ActiveLow<Input<'static>>,
>;

/// The three encoders (each its own timer type).
pub type NucleoEncoders = (QeiEncoder<TIM2>, QeiEncoder<TIM3>, QeiEncoder<TIM4>);

/// The control clock: embassy-time's (TIM15 through its time driver), in µs since boot.
pub struct EmbassyClock;

impl TickClock for EmbassyClock {
    fn now_us(&mut self) -> u64 {
        embassy_time::Instant::now().as_micros()
    }
}

/// The board as the agents see it. Its encoders are sampled by each control tick itself.
pub type NucleoIo = BoardIo<[NucleoDrive; 3], NucleoEncoders, FdcanPort, EmbassyClock, TickSampler>;

static TX: StaticCell<TxFdBuf<TX_BUF>> = StaticCell::new();
static RX: StaticCell<RxFdBuf<RX_BUF>> = StaticCell::new();

fn out(pin: embassy_stm32::Peri<'static, impl embassy_stm32::gpio::Pin>) -> Output<'static> {
    Output::new(pin, Level::Low, Speed::Low)
}

fn fault(
    pin: embassy_stm32::Peri<'static, impl embassy_stm32::gpio::Pin>,
) -> ActiveLow<Input<'static>> {
    ActiveLow(Input::new(pin, Pull::Up))
}

/// Builds the board from the part's peripherals (after `embassy_stm32::init` with
/// [`crate::clocks::config`]). The drives start disabled: enable pins low, duty 0. `None` if the
/// CAN buffers were taken already (a second call: there is one board).
pub fn board(p: Peripherals) -> Option<NucleoIo> {
    let pwm = SimplePwm::new(
        p.TIM1,
        Some(PwmPin::new(p.PA8, OutputType::PushPull)),
        Some(PwmPin::new(p.PA9, OutputType::PushPull)),
        Some(PwmPin::new(p.PA10, OutputType::PushPull)),
        None,
        khz(PWM_KHZ),
        CountingMode::EdgeAlignedUp,
    );
    let mut ch = pwm.split();
    ch.ch1.enable();
    ch.ch2.enable();
    ch.ch3.enable();
    let drives = [
        Drive {
            pwm: ch.ch1,
            dir: out(p.PB0),
            enable: out(p.PC6),
            fault: fault(p.PC9),
        },
        Drive {
            pwm: ch.ch2,
            dir: out(p.PB1),
            enable: out(p.PC7),
            fault: fault(p.PC10),
        },
        Drive {
            pwm: ch.ch3,
            dir: out(p.PB2),
            enable: out(p.PC8),
            fault: fault(p.PC11),
        },
    ];

    let qc = qei::Config::default();
    let encoders = (
        QeiEncoder::new(Qei::new(p.TIM2, p.PA0, p.PA1, qc)),
        QeiEncoder::new(Qei::new(p.TIM3, p.PA6, p.PA7, qc)),
        QeiEncoder::new(Qei::new(p.TIM4, p.PB6, p.PB7, qc)),
    );

    let mut cfg = CanConfigurator::new(p.FDCAN1, p.PA11, p.PA12, Irqs);
    let config = cfg
        .config()
        .set_nominal_bit_timing(fdcan::nominal_timing())
        .set_data_bit_timing(fdcan::data_timing())
        .set_frame_transmit(can::config::FrameTransmissionConfig::AllowFdCanAndBRS)
        .set_automatic_bus_off_recovery(true);
    cfg.set_config(config);
    let tx = TX.try_init(TxFdBuf::new())?;
    let rx = RX.try_init(RxFdBuf::new())?;
    let can = cfg.into_normal_mode();
    fdcan::enable_tdc();
    let can = can.buffered_fd(tx, rx);

    Some(BoardIo {
        drives,
        encoders,
        can: FdcanPort::new(can),
        clock: EmbassyClock,
        sampler: TickSampler::new(crate::PERIOD_US),
    })
}
