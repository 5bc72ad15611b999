//! GPIO on the PAC: the pin set-up the board needs (push-pull outputs, inputs with pull-up,
//! alternate functions) and embedded-hal 1.0 [`OutputPin`] / [`InputPin`] for the drives'
//! direction, enable and fault pins. Each register field is written through masks of the pin
//! number (`& 15`), so no access can index out of range.

use core::convert::Infallible;
use embedded_hal::digital::{ErrorType, InputPin, OutputPin};
use stm32_metapac::gpio::Gpio;
use stm32_metapac::gpio::regs::Bsrr;

/// MODER values.
const MODE_OUTPUT: u32 = 0b01;
const MODE_AF: u32 = 0b10;
const MODE_INPUT: u32 = 0b00;
/// OSPEEDR: low (the direction and enable pins) and very high (the PWM and CAN pins, as
/// embassy-stm32 set them).
const SPEED_LOW: u32 = 0b00;
const SPEED_VERY_HIGH: u32 = 0b11;
/// PUPDR.
const PULL_NONE: u32 = 0b00;
const PULL_UP: u32 = 0b01;

/// Replaces the `width`-bit field of pin `n` in a register value.
const fn field(reg: u32, n: u8, width: u32, value: u32) -> u32 {
    let shift = (n as u32 & 15) * width;
    let mask = ((1 << width) - 1) << shift;
    (reg & !mask) | ((value << shift) & mask)
}

const _: () = {
    assert!(field(0, 0, 2, MODE_AF) == 0b10);
    assert!(field(u32::MAX, 15, 2, MODE_INPUT) == 0x3FFF_FFFF);
    // AFR: pin 7's field is bits 31:28
    assert!(field(0, 7, 4, 9) == 0x9000_0000);
    assert!(field(0xFFFF_FFFF, 12, 1, 0) == !(1 << 12));
    // a value wider than the field does not spill into the next pin's
    assert!(field(0, 3, 2, 0b111) == 0b11 << 6);
};

/// One pin of a port: the port's registers and the pin number (0–15).
#[derive(Clone, Copy)]
pub struct Pin {
    port: Gpio,
    n: u8,
}

impl Pin {
    pub const fn new(port: Gpio, n: u8) -> Self {
        Self { port, n: n & 15 }
    }

    fn mode(self, mode: u32, speed: u32, pull: u32) {
        let n = self.n;
        self.port.pupdr().modify(|w| w.0 = field(w.0, n, 2, pull));
        self.port
            .ospeedr()
            .modify(|w| w.0 = field(w.0, n, 2, speed));
        // push-pull (OTYPER bit 0)
        self.port.otyper().modify(|w| w.0 = field(w.0, n, 1, 0));
        self.port.moder().modify(|w| w.0 = field(w.0, n, 2, mode));
    }

    /// A push-pull output, low first (the level is set before the pin drives it).
    pub fn output_low(self) -> Output {
        let out = Output(self);
        out.write(false);
        self.mode(MODE_OUTPUT, SPEED_LOW, PULL_NONE);
        out
    }

    /// An input with the internal pull-up.
    pub fn input_pull_up(self) -> Input {
        self.mode(MODE_INPUT, SPEED_LOW, PULL_UP);
        Input(self)
    }

    /// Alternate function `af` (0–15), push-pull, very high speed, no pull (the CAN RX and encoder
    /// inputs take it as inputs).
    pub fn alternate(self, af: u8) {
        let n = self.n;
        let afr = self.port.afr(usize::from(n >= 8));
        afr.modify(|w| w.0 = field(w.0, n & 7, 4, u32::from(af & 15)));
        self.mode(MODE_AF, SPEED_VERY_HIGH, PULL_NONE);
    }

    fn mask(self) -> u32 {
        1 << self.n
    }
}

/// A push-pull output pin.
pub struct Output(Pin);

impl Output {
    fn write(&self, high: bool) {
        let m = self.0.mask();
        // BSRR: bits 0–15 set, 16–31 reset; one write, no read-modify-write
        let bits = if high { m } else { m << 16 };
        self.0.port.bsrr().write_value(Bsrr(bits));
    }
}

impl ErrorType for Output {
    type Error = Infallible;
}

impl OutputPin for Output {
    fn set_low(&mut self) -> Result<(), Infallible> {
        self.write(false);
        Ok(())
    }
    fn set_high(&mut self) -> Result<(), Infallible> {
        self.write(true);
        Ok(())
    }
}

/// An input pin.
pub struct Input(Pin);

impl ErrorType for Input {
    type Error = Infallible;
}

impl InputPin for Input {
    fn is_high(&mut self) -> Result<bool, Infallible> {
        Ok(self.0.port.idr().read().0 & self.0.mask() != 0)
    }
    fn is_low(&mut self) -> Result<bool, Infallible> {
        self.is_high().map(|h| !h)
    }
}
