//! FDCAN1 (PA11 RX, PA12 TX) at 1 Mbit/s nominal and 5 Mbit/s data with bit-rate switching, and
//! the adapter to the agents' [`CanTransport`] / [`CanController`].
//!
//! # Bit timing, by hand for the 85 MHz kernel clock ([`crate::clocks::FDCAN_HZ`])
//!
//! One time quantum (tq) is prescaler / 85 MHz. A bit is sync (1 tq) + seg1 (propagation +
//! phase 1) + seg2 (phase 2); the sample point is after sync + seg1.
//!
//! | phase   | rate       | prescaler | tq       | tq/bit | seg1 | seg2 | SJW | sample point |
//! |---------|------------|-----------|----------|--------|------|------|-----|--------------|
//! | nominal | 1 Mbit/s   | 1         | 11.76 ns | 85     | 67   | 17   | 17  | 68/85 = 80.0 % |
//! | data    | 5 Mbit/s   | 1         | 11.76 ns | 17     | 13   | 3    | 3   | 14/17 = 82.4 % |
//!
//! Why by hand: embassy's automatic search (`set_bitrate`, `set_fd_data_bitrate`) looks at ≤ 10
//! tq per bit and unwraps — at 85 MHz there is no ≤ 10-tq solution for 5 Mbit/s (8.5 tq at
//! prescaler 2), so it would panic at start-up. The same prescaler in both phases (CiA 601-3's
//! recommendation) keeps one tq for the whole frame; SJW = seg2 in both phases gives the widest
//! resynchronisation the sample point allows. All fields are in range (NTSEG1 ≤ 256, NTSEG2 and
//! NSJW ≤ 128, DTSEG1 ≤ 32, DTSEG2 and DSJW ≤ 16); the asserts below check the arithmetic.
//!
//! # Transceiver delay compensation
//!
//! At 5 Mbit/s a bit is 200 ns, less than a transceiver's loop delay (TX → bus → RX, typically
//! 100–250 ns), so the transmitter would sample its own bits after they ended. TDC makes it sample
//! at the measured delay plus an offset: TDCO = the data sample point in minimum time quanta,
//! (DTSEG1 + 1) × DBRP = 14, with the filter window TDCF = TDCO + 1 = 15. embassy 0.6.0 never
//! writes TDCR or DBTP.TDC (`fd/config.rs`: "stm32g4 does not export the TDC field"), so
//! [`enable_tdc`] writes them through the PAC, with the controller back in configuration mode.
//!
//! Bus-off: embassy's interrupt handler starts the recovery sequence (clears `CCCR.INIT`) when
//! automatic bus-off recovery is on (the default); the controller rejoins after 128 × 11
//! recessive bits (1.4 ms at 1 Mbit/s). [`CanController::state`] reads `PSR.BO`/`PSR.EP`.

use agent_core::board::{CanController, CanTransport};
use agent_core::io::CanState;
use core::num::{NonZeroU8, NonZeroU16};
use embassy_stm32::can::config::{DataBitTiming, NominalBitTiming};
use embassy_stm32::can::enums::{BusError, BusErrorMode};
use embassy_stm32::can::frame::{FdFrame, Header};
use embassy_stm32::can::{BufferedCanFd, BufferedFdCanReceiver, BufferedFdCanSender};
use embedded_can::{Id, StandardId};
use protocol::Frame;

/// Nominal phase: prescaler, seg1, seg2, SJW.
pub const NOMINAL: (u16, u8, u8, u8) = (1, 67, 17, 17);
/// Data phase: prescaler, seg1, seg2, SJW.
pub const DATA: (u16, u8, u8, u8) = (1, 13, 3, 3);
/// TDC offset and filter window \[minimum time quanta\].
pub const TDCO: u8 = (DATA.1 + 1) * DATA.0 as u8;
pub const TDCF: u8 = TDCO + 1;

/// Kernel clock periods per bit of a timing: prescaler × (sync + seg1 + seg2).
const fn tq_per_bit(t: (u16, u8, u8, u8)) -> u32 {
    t.0 as u32 * (1 + t.1 as u32 + t.2 as u32)
}

/// The bit rate a timing gives at the kernel clock \[bit/s\].
const fn bitrate(t: (u16, u8, u8, u8)) -> u32 {
    crate::clocks::FDCAN_HZ / tq_per_bit(t)
}

const _: () = {
    assert!(bitrate(NOMINAL) == 1_000_000);
    assert!(bitrate(DATA) == 5_000_000);
    // exact: no remainder
    assert!(crate::clocks::FDCAN_HZ.is_multiple_of(1_000_000 * tq_per_bit(NOMINAL)));
    assert!(crate::clocks::FDCAN_HZ.is_multiple_of(5_000_000 * tq_per_bit(DATA)));
    assert!(NOMINAL.3 <= NOMINAL.2 && DATA.3 <= DATA.2);
    assert!(DATA.1 <= 32 && DATA.2 <= 16 && NOMINAL.2 <= 128);
    // TDC needs a data prescaler of 1 or 2
    assert!(DATA.0 <= 2 && TDCO <= 127 && TDCF <= 127);
};

/// Frames buffered each way between the interrupt handler and the control loop: one tick's
/// worth (the agent sends ≤ 8, receives ≤ 16 per tick).
pub const TX_BUF: usize = 16;
pub const RX_BUF: usize = 32;

fn nz8(v: u8) -> NonZeroU8 {
    NonZeroU8::new(v).unwrap_or(NonZeroU8::MIN)
}

fn nz16(v: u16) -> NonZeroU16 {
    NonZeroU16::new(v).unwrap_or(NonZeroU16::MIN)
}

/// The nominal timing as embassy takes it.
pub fn nominal_timing() -> NominalBitTiming {
    NominalBitTiming {
        prescaler: nz16(NOMINAL.0),
        seg1: nz8(NOMINAL.1),
        seg2: nz8(NOMINAL.2),
        sync_jump_width: nz8(NOMINAL.3),
    }
}

/// The data timing as embassy takes it (its TDC flag is not applied by the driver: [`enable_tdc`]).
pub fn data_timing() -> DataBitTiming {
    DataBitTiming {
        transceiver_delay_compensation: true,
        prescaler: nz16(DATA.0),
        seg1: nz8(DATA.1),
        seg2: nz8(DATA.2),
        sync_jump_width: nz8(DATA.3),
    }
}

/// Turns on transceiver delay compensation on FDCAN1 (TDCO = [`TDCO`], TDCF = [`TDCF`]): back to
/// configuration mode (`CCCR.INIT`, then `CCE`), `DBTP.TDC` and `TDCR`, then normal operation.
pub fn enable_tdc() {
    let r = embassy_stm32::pac::FDCAN1;
    r.cccr().modify(|w| w.set_init(true));
    while !r.cccr().read().init() {}
    r.cccr().modify(|w| w.set_cce(true));
    r.dbtp().modify(|w| w.set_tdc(true));
    r.tdcr().write(|w| {
        w.set_tdco(TDCO);
        w.set_tdcf(TDCF);
    });
    r.cccr().modify(|w| {
        w.set_cce(false);
        w.set_init(false);
    });
    while r.cccr().read().init() {}
}

/// Why the port could not carry a frame.
#[derive(Debug)]
pub enum PortError {
    /// The transmit buffer is full (the interrupt handler has not drained it).
    QueueFull,
    /// A frame the driver would not build (cannot happen for a `protocol::Frame`).
    Frame,
    /// A received frame the cell does not use (extended identifier, or not a valid FD length).
    Foreign,
    /// The controller reported a bus error with a received frame.
    Bus(BusError),
}

/// FDCAN1 as the agents' CAN port.
pub struct FdcanPort {
    can: BufferedCanFd<'static, TX_BUF, RX_BUF>,
    tx: BufferedFdCanSender,
    rx: BufferedFdCanReceiver,
}

impl FdcanPort {
    pub fn new(can: BufferedCanFd<'static, TX_BUF, RX_BUF>) -> Self {
        let tx = can.writer();
        let rx = can.reader();
        Self { can, tx, rx }
    }
}

impl CanTransport for FdcanPort {
    type Error = PortError;

    fn transmit(&mut self, frame: &Frame) -> Result<(), PortError> {
        let id = StandardId::new(frame.id()).ok_or(PortError::Frame)?;
        let data = frame.data();
        // FD format, bit-rate switching on
        let header = Header::new_fd(Id::Standard(id), data.len() as u8, false, true);
        let fd = FdFrame::new(header, data).map_err(|_| PortError::Frame)?;
        self.tx.try_write(fd).map_err(|_| PortError::QueueFull)
    }

    fn receive(&mut self) -> Result<Option<Frame>, PortError> {
        match self.rx.try_receive() {
            Err(_) => Ok(None),
            Ok(Err(e)) => Err(PortError::Bus(e)),
            Ok(Ok(env)) => match env.frame.id() {
                Id::Standard(s) => Frame::new(s.as_raw(), env.frame.data())
                    .map(Some)
                    .map_err(|_| PortError::Foreign),
                Id::Extended(_) => Err(PortError::Foreign),
            },
        }
    }
}

impl CanController for FdcanPort {
    fn state(&mut self) -> CanState {
        match self.can.properties().bus_error_mode() {
            BusErrorMode::ErrorActive => CanState::ErrorActive,
            BusErrorMode::ErrorPassive => CanState::ErrorPassive,
            BusErrorMode::BusOff => CanState::BusOff,
        }
    }
}
