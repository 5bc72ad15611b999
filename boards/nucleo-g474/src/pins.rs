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
//! manual's pinout and have not been checked on a board. The alternate-function numbers are
//! those of embassy-stm32 0.6.0's pin tables for the part (generated from ST's data; its
//! `TimerPin`/`RxPin` bounds checked them when this crate was on embassy's HAL).

use crate::clock::{ClockSampler, MicrosClock};
use crate::encoder::{self, QeiEncoder};
use crate::fdcan::{self, FdcanPort};
use crate::gpio::{Input, Output, Pin};
use crate::pwm::{self, PwmChannel};
use agent_core::board::{ActiveLow, BoardIo, Drive};
use stm32_metapac::{GPIOA, GPIOB, GPIOC, RCC};

/// Alternate functions (RM0440 / the datasheet's AF table).
const AF_TIM2: u8 = 1;
const AF_TIM3_TIM4: u8 = 2;
const AF_TIM1: u8 = 6;
const AF_FDCAN1: u8 = 9;

/// One drive: a TIM1 channel, direction and enable outputs, an active-low fault input.
pub type NucleoDrive = Drive<PwmChannel, Output, Output, ActiveLow<Input>>;

/// The board as the agents see it. Its encoders are sampled by each control tick itself.
pub type NucleoIo =
    BoardIo<[NucleoDrive; 3], [QeiEncoder; 3], FdcanPort, MicrosClock, ClockSampler>;

fn drive(pwm: PwmChannel, dir: Pin, enable: Pin, fault: Pin) -> NucleoDrive {
    Drive {
        pwm,
        dir: dir.output_low(),
        enable: enable.output_low(),
        fault: ActiveLow(fault.input_pull_up()),
    }
}

/// Builds the board (after [`crate::clocks::init`]). The drives start disabled: enable pins
/// low, duty 0. `None` if FDCAN1 could not be started (the drives stay off).
pub fn board() -> Option<NucleoIo> {
    RCC.ahb2enr().modify(|w| {
        w.set_gpioaen(true);
        w.set_gpioben(true);
        w.set_gpiocen(true);
    });
    // read back: the clocks are on before the first register access
    let _ = RCC.ahb2enr().read();
    let drives = [
        drive(
            PwmChannel::ch1(),
            Pin::new(GPIOB, 0),
            Pin::new(GPIOC, 6),
            Pin::new(GPIOC, 9),
        ),
        drive(
            PwmChannel::ch2(),
            Pin::new(GPIOB, 1),
            Pin::new(GPIOC, 7),
            Pin::new(GPIOC, 10),
        ),
        drive(
            PwmChannel::ch3(),
            Pin::new(GPIOB, 2),
            Pin::new(GPIOC, 8),
            Pin::new(GPIOC, 11),
        ),
    ];
    pwm::init();
    for n in [8, 9, 10] {
        Pin::new(GPIOA, n).alternate(AF_TIM1);
    }

    for n in [0, 1] {
        Pin::new(GPIOA, n).alternate(AF_TIM2);
    }
    for (port, n) in [(GPIOA, 6), (GPIOA, 7), (GPIOB, 6), (GPIOB, 7)] {
        Pin::new(port, n).alternate(AF_TIM3_TIM4);
    }
    let (e1, e2, e3) = encoder::init();

    Pin::new(GPIOA, 11).alternate(AF_FDCAN1);
    Pin::new(GPIOA, 12).alternate(AF_FDCAN1);
    if !fdcan::init() {
        return None;
    }

    Some(BoardIo {
        drives,
        encoders: [e1, e2, e3],
        can: FdcanPort::new(),
        clock: MicrosClock::start(),
        sampler: ClockSampler,
    })
}
