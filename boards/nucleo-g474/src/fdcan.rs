//! FDCAN1 (PA11 RX, PA12 TX) at 1 Mbit/s nominal and 5 Mbit/s data with bit-rate switching: a
//! small polled driver on the PAC, and the adapter to the agents' [`CanTransport`] /
//! [`CanController`].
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
//! Why by hand: embassy-stm32's automatic search (`set_bitrate`, `set_fd_data_bitrate`) looks at
//! ≤ 10 tq per bit and unwraps — at 85 MHz there is no ≤ 10-tq solution for 5 Mbit/s (8.5 tq at
//! prescaler 2). The same prescaler in both phases (CiA 601-3's recommendation) keeps one tq for
//! the whole frame; SJW = seg2 in both phases gives the widest resynchronisation the sample point
//! allows. The asserts below check the arithmetic and each register field's range.
//!
//! # Transceiver delay compensation
//!
//! At 5 Mbit/s a bit is 200 ns, less than a transceiver's loop delay (TX → bus → RX, typically
//! 100–250 ns), so the transmitter would sample its own bits after they ended. TDC makes it sample
//! at the measured delay plus an offset: TDCO = the data sample point in minimum time quanta,
//! (DTSEG1 + 1) × DBRP = 14, with the filter window TDCF = TDCO + 1 = 15. [`init`] writes
//! `DBTP.TDC` and `TDCR` with the bit timing, in the configuration window (`CCCR.INIT` + `CCE`).
//!
//! # Bus-off
//!
//! The controller sets `CCCR.INIT` on bus-off; [`FdcanPort::poll`] (called all the time between
//! ticks) clears it again, which starts the recovery sequence at once (as embassy's interrupt
//! handler did with automatic bus-off recovery, and the HIL's bus models): the controller rejoins
//! after 128 × 11 recessive bits (1.4 ms at 1 Mbit/s) and reports bus-off (`PSR.BO`, the agent's
//! `CanState::BusOff`) until then.
//!
//! # The driver
//!
//! Polled, no interrupts: the control loop calls [`FdcanPort::poll`] while it waits for the next
//! tick, which moves received frames from the 3-element RX FIFO 0 into a software queue and
//! queued frames into the 3 TX buffers (priority queue mode: the lowest identifier pending is
//! sent first, as with embassy's default); `run_tick`'s receive and transmit poll it too. The
//! longest the FIFO goes unserved is the agent's tick (≈ 6 000 instructions at most in the QEMU
//! measurement: ≈ 40 µs), while three of the shortest FD frames take ≈ 100 µs on the bus
//! (≈ 35 µs each: arbitration and end at 1 Mbit/s).
//!
//! The message RAM has the G4's fixed layout (RM0440, FDCAN message RAM: 28 standard and 8
//! extended filter elements, 3 + 3 RX FIFO elements, 3 TX event FIFO elements, 3 TX buffers,
//! each RX/TX element 18 words for 64-byte payloads; the PAC's `fdcanram` block has the same
//! offsets, checked below). It is accessed by 32-bit volatile reads and writes at word offsets
//! checked against its size, so no access can leave it or panic. No acceptance filter is set:
//! all standard data frames go to RX FIFO 0; extended-identifier and remote frames, which the
//! cell does not use, are rejected by the global filter (embassy's driver passed them up, and
//! the port answered an extended one with an error).

use agent_core::board::{CanController, CanTransport};
use agent_core::io::CanState;
use protocol::Frame;
use stm32_metapac::FDCAN1;
use stm32_metapac::can::regs::{Ie, Ile, Txbar};
use stm32_metapac::can::vals::{Anfe, Anfs, Tfqm};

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
    // the register fields hold value − 1: NBRP 9 bits, NTSEG1 8, NTSEG2 and NSJW 7; DBRP 5,
    // DTSEG1 5, DTSEG2 and DSJW 4
    assert!(NOMINAL.0 >= 1 && NOMINAL.0 <= 512 && NOMINAL.1 >= 1 && NOMINAL.2 >= 1);
    assert!(NOMINAL.2 <= 128 && NOMINAL.3 >= 1 && NOMINAL.3 <= 128);
    assert!(DATA.0 >= 1 && DATA.0 <= 32 && DATA.1 >= 1 && DATA.1 <= 32);
    assert!(DATA.2 >= 1 && DATA.2 <= 16 && DATA.3 >= 1 && DATA.3 <= 16);
    // TDC needs a data prescaler of 1 or 2; TDCO and TDCF are 7-bit
    assert!(DATA.0 <= 2 && TDCO <= 127 && TDCF <= 127);
};

/// FDCAN1's message RAM, in 32-bit words from its start.
mod ram {
    /// Start of FDCAN1's message RAM (SRAMCAN).
    const BASE: usize = 0x4000_A400;
    /// Words of one RX FIFO / TX buffer element: 2 header words + 64 data bytes.
    pub const ELEMENT_WORDS: usize = 18;
    /// Elements of each RX FIFO and of the TX buffers.
    pub const ELEMENTS: usize = 3;
    /// After 28 standard filter elements (1 word each) and 8 extended ones (2 words each).
    pub const RX_FIFO0: usize = 28 + 8 * 2;
    const RX_FIFO1: usize = RX_FIFO0 + ELEMENTS * ELEMENT_WORDS;
    /// 3 TX event FIFO elements of 2 words.
    const TX_EVENTS: usize = RX_FIFO1 + ELEMENTS * ELEMENT_WORDS;
    pub const TX_BUFFERS: usize = TX_EVENTS + ELEMENTS * 2;
    /// FDCAN1's whole message RAM (FDCAN2's starts right after it).
    pub const WORDS: usize = TX_BUFFERS + ELEMENTS * ELEMENT_WORDS;

    const _: () = {
        // the byte offsets of the PAC's `fdcanram` block, its base and FDCAN2's RAM
        assert!(RX_FIFO0 * 4 == 0x0B0 && RX_FIFO1 * 4 == 0x188);
        assert!(TX_EVENTS * 4 == 0x260 && TX_BUFFERS * 4 == 0x278);
        assert!(BASE + WORDS * 4 == 0x4000_A750);
    };

    /// The PAC's FDCANRAM1 is at [`BASE`].
    pub fn base_matches_pac() -> bool {
        stm32_metapac::FDCANRAM1.as_ptr() as usize == BASE
    }

    /// Writes word `i` of the message RAM (nothing outside it).
    pub fn write(i: usize, value: u32) {
        if i < WORDS {
            // SAFETY: i < WORDS: a word inside FDCAN1's message RAM (always mapped, 32-bit
            // accessible); the controller reads a TX element only after it is requested.
            unsafe { ((BASE + i * 4) as *mut u32).write_volatile(value) }
        }
    }

    /// Reads word `i` of the message RAM (0 outside it).
    pub fn read(i: usize) -> u32 {
        if i < WORDS {
            // SAFETY: as in `write`; the controller does not write an RX element between the
            // fill level showing it and its acknowledgement.
            unsafe { ((BASE + i * 4) as *const u32).read_volatile() }
        } else {
            0
        }
    }
}

/// Payload length of each data length code (ISO 11898-1 CAN FD).
const DLC_LEN: [u8; 16] = [0, 1, 2, 3, 4, 5, 6, 7, 8, 12, 16, 20, 24, 32, 48, 64];

const _: () = {
    let mut i = 0;
    while i < 16 {
        assert!(DLC_LEN[i] as usize == protocol::frame::FD_LENGTHS[i]);
        i += 1;
    }
};

/// The length of a received frame's DLC: an FD frame's from the table, a classic one's at most 8.
const fn dlc_len(dlc: u32, fd: bool) -> usize {
    // masked to 0–15: the index is in the table (no bounds-check panic survives)
    let dlc = (dlc & 0xF) as usize;
    if fd {
        DLC_LEN[dlc] as usize
    } else if dlc < 8 {
        dlc
    } else {
        8
    }
}

/// The DLC of an FD payload length (`None`: not a valid FD length).
const fn len_dlc(len: usize) -> Option<u32> {
    let mut d = 0;
    while d < DLC_LEN.len() {
        if DLC_LEN[d] as usize == len {
            return Some(d as u32);
        }
        d += 1;
    }
    None
}

const _: () = {
    // every DLC round-trips; lengths between the table's are none; classic DLCs stop at 8
    let mut d = 0;
    while d < 16 {
        assert!(matches!(len_dlc(dlc_len(d, true)), Some(x) if x == d));
        d += 1;
    }
    assert!(len_dlc(10).is_none() && len_dlc(33).is_none() && len_dlc(65).is_none());
    assert!(dlc_len(5, false) == 5 && dlc_len(9, false) == 8 && dlc_len(15, false) == 8);
    assert!(dlc_len(0x1F, true) == 64);
};

/// Sets up FDCAN1 and starts it (kernel clock from [`crate::clocks::init`], pins PA11/PA12 on
/// AF9 by the caller): bit timing and TDC, FD with bit-rate switching, automatic
/// retransmission, the global filter, priority TX queue, no interrupts. False (and the
/// controller left in its configuration mode, off the bus) if the PAC's message RAM address is
/// not the one this driver uses.
pub fn init() -> bool {
    stm32_metapac::RCC
        .apb1enr1()
        .modify(|w| w.set_fdcanen(true));
    // read back: the clock is on before the first register access
    let _ = stm32_metapac::RCC.apb1enr1().read();
    let r = FDCAN1;
    // out of clock stop (its reset state is running; as embassy's start-up does)
    r.cccr().modify(|w| w.set_csr(false));
    while r.cccr().read().csa() {}
    r.cccr().modify(|w| w.set_init(true));
    while !r.cccr().read().init() {}
    r.cccr().modify(|w| w.set_cce(true));
    if !ram::base_matches_pac() {
        return false;
    }

    // the RAM's content is undefined after power-up
    for i in 0..ram::WORDS {
        ram::write(i, 0);
    }
    r.rxgfc().write(|w| {
        w.set_lss(0);
        w.set_lse(0);
        w.set_anfs(Anfs::ACCEPT_FIFO_0);
        w.set_anfe(Anfe::REJECT);
        w.set_rrfs(true);
        w.set_rrfe(true);
        // blocking: a full FIFO keeps its frames, a new one is lost
        w.set_f0om(false);
    });
    r.txbc().write(|w| w.set_tfqm(Tfqm::QUEUE));
    r.ie().write_value(Ie(0));
    r.ile().write_value(Ile(0));

    r.nbtp().write(|w| {
        w.set_nbrp(NOMINAL.0 - 1);
        w.set_ntseg1(NOMINAL.1 - 1);
        w.set_ntseg2(NOMINAL.2 - 1);
        w.set_nsjw(NOMINAL.3 - 1);
    });
    r.dbtp().write(|w| {
        w.set_dbrp(DATA.0 as u8 - 1);
        w.set_dtseg1(DATA.1 - 1);
        w.set_dtseg2(DATA.2 - 1);
        w.set_dsjw(DATA.3 - 1);
        w.set_tdc(true);
    });
    r.tdcr().write(|w| {
        w.set_tdco(TDCO);
        w.set_tdcf(TDCF);
    });
    r.cccr().modify(|w| {
        w.set_fdoe(true);
        w.set_brse(true);
        // automatic retransmission, protocol exception handling, ISO CRC
        w.set_dar(false);
        w.set_pxhd(false);
        w.set_niso(false);
    });
    r.cccr().modify(|w| {
        w.set_cce(false);
        w.set_init(false);
    });
    while r.cccr().read().init() {}
    true
}

/// Frames queued each way between the controller and the control loop: one tick's worth (the
/// agent sends ≤ 8, receives ≤ 16 per tick), as embassy's buffered driver had.
pub const TX_BUF: usize = 16;
pub const RX_BUF: usize = 32;

/// Why the port could not carry a frame.
#[derive(Debug)]
pub enum PortError {
    /// The transmit queue is full (the controller has not sent the frames before).
    QueueFull,
    /// A frame whose length is no CAN FD length (cannot happen for a `protocol::Frame`).
    Frame,
}

/// FDCAN1 as the agents' CAN port: software queues in front of its RX FIFO 0 and TX buffers.
pub struct FdcanPort {
    rx: heapless::Deque<Frame, RX_BUF>,
    tx: heapless::Deque<Frame, TX_BUF>,
    /// Received frames lost: RX FIFO 0 overflows (the software queue was full), and elements
    /// that were no frame of the cell's.
    pub rx_lost: u32,
}

impl FdcanPort {
    /// The port of the controller [`init`] started.
    pub fn new() -> Self {
        Self {
            rx: heapless::Deque::new(),
            tx: heapless::Deque::new(),
            rx_lost: 0,
        }
    }

    /// Starts the bus-off recovery if the controller is off the bus, moves received frames into
    /// the RX queue (while it has room) and queued frames into free TX buffers. Bounded: at most
    /// the FIFO's and the buffers' elements each.
    pub fn poll(&mut self) {
        recover_bus_off();
        for _ in 0..ram::ELEMENTS {
            if self.rx.is_full() || !self.receive_one() {
                break;
            }
        }
        for _ in 0..ram::ELEMENTS {
            if !self.send_one() {
                break;
            }
        }
    }

    /// Takes one frame from RX FIFO 0 into the RX queue; false if the FIFO was empty.
    fn receive_one(&mut self) -> bool {
        let r = FDCAN1;
        let status = r.rxfs(0).read();
        if status.rfl() {
            // a frame was lost to a full FIFO (the flag is IR.RF0L)
            self.rx_lost = self.rx_lost.wrapping_add(1);
            r.ir().write(|w| w.set_rfl(0, true));
        }
        if status.ffl() == 0 {
            return false;
        }
        let index = usize::from(status.fgi()).min(ram::ELEMENTS - 1);
        let frame = read_element(ram::RX_FIFO0 + index * ram::ELEMENT_WORDS);
        r.rxfa(0).write(|w| w.set_fai(status.fgi()));
        let kept = frame.is_some_and(|f| self.rx.push_back(f).is_ok());
        if !kept {
            self.rx_lost = self.rx_lost.wrapping_add(1);
        }
        true
    }

    /// Writes the oldest queued frame into a free TX buffer and requests its transmission; false
    /// if there was none or no free buffer.
    fn send_one(&mut self) -> bool {
        let r = FDCAN1;
        let status = r.txfqs().read();
        let index = usize::from(status.tfqpi());
        if status.tfqf() || index >= ram::ELEMENTS {
            return false;
        }
        let Some(frame) = self.tx.pop_front() else {
            return false;
        };
        // `transmit` queued only frames with an FD length
        let dlc = len_dlc(frame.data().len()).unwrap_or(0);
        let base = ram::TX_BUFFERS + index * ram::ELEMENT_WORDS;
        // T0: the standard identifier in bits 28:18 (ESI, XTD, RTR 0)
        ram::write(base, u32::from(frame.id() & 0x7FF) << 18);
        // T1: FDF (21), BRS (20), DLC (19:16); no TX event, message marker 0
        ram::write(base + 1, (1 << 21) | (1 << 20) | (dlc << 16));
        for (w, chunk) in frame.data().chunks(4).enumerate() {
            let mut b = [0u8; 4];
            for (d, s) in b.iter_mut().zip(chunk) {
                *d = *s;
            }
            ram::write(base + 2 + w, u32::from_le_bytes(b));
        }
        r.txbar().write_value(Txbar(1 << index));
        true
    }
}

impl Default for FdcanPort {
    fn default() -> Self {
        Self::new()
    }
}

/// The RX FIFO element at word `base` as a frame (`None`: an extended or remote frame, which
/// the global filter does not let through).
fn read_element(base: usize) -> Option<Frame> {
    let r0 = ram::read(base);
    let r1 = ram::read(base + 1);
    // XTD (30) or RTR (29)
    if r0 & (0b11 << 29) != 0 {
        return None;
    }
    let id = ((r0 >> 18) & 0x7FF) as u16;
    let len = dlc_len(r1 >> 16, r1 & (1 << 21) != 0);
    let mut data = [0u8; protocol::MAX_FD_PAYLOAD];
    for (w, chunk) in data.chunks_exact_mut(4).enumerate().take(len.div_ceil(4)) {
        for (d, s) in chunk.iter_mut().zip(ram::read(base + 2 + w).to_le_bytes()) {
            *d = s;
        }
    }
    Frame::new(id, data.get(..len)?).ok()
}

impl CanTransport for FdcanPort {
    type Error = PortError;

    fn transmit(&mut self, frame: &Frame) -> Result<(), PortError> {
        if len_dlc(frame.data().len()).is_none() {
            return Err(PortError::Frame);
        }
        self.tx
            .push_back(*frame)
            .map_err(|_| PortError::QueueFull)?;
        self.poll();
        Ok(())
    }

    fn receive(&mut self) -> Result<Option<Frame>, PortError> {
        if self.rx.is_empty() {
            self.poll();
        }
        Ok(self.rx.pop_front())
    }
}

/// Clears the `CCCR.INIT` the controller sets on bus-off, which starts its recovery sequence
/// (after [`init`], `INIT` is set only by a bus-off).
fn recover_bus_off() {
    let r = FDCAN1;
    if r.cccr().read().init() && r.psr().read().bo() {
        r.cccr().modify(|w| w.set_init(false));
    }
}

impl CanController for FdcanPort {
    /// `PSR.BO`/`PSR.EP`.
    fn state(&mut self) -> CanState {
        let psr = FDCAN1.psr().read();
        if psr.bo() {
            CanState::BusOff
        } else if psr.ep() {
            CanState::ErrorPassive
        } else {
            CanState::ErrorActive
        }
    }
}
