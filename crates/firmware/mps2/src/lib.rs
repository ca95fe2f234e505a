//! A minimal device crate for QEMU's `mps2-an386` (ARM's AN386 FPGA image of the MPS2 board: a
//! Cortex-M4F with CMSDK peripherals). No PAC exists for it; RTIC needs of one only:
//!
//! * [`Interrupt`], the machine's interrupt numbers (an `InterruptNumber`), re-exported as
//!   [`interrupt`] (the name RTIC looks vectors up by, as in svd2rust PACs);
//! * [`NVIC_PRIO_BITS`];
//! * the interrupt part of the vector table, `__INTERRUPTS`, with weak default handlers in
//!   `device.x` (cortex-m-rt's `device` feature).
//!
//! Plus a driver for the two CMSDK APB timers ([`Timer`]), the firmware's periodic release.
//!
//! The numbers, addresses and clock are those of QEMU's model of the board (`hw/arm/mps2.c`):
//! TIMER0 at `0x4000_0000` on IRQ 8, TIMER1 at `0x4000_1000` on IRQ 9, both clocked by the 25 MHz
//! system clock ([`SYSCLK_HZ`]), which also clocks the core and SysTick; UARTs 0–4 on IRQs 0–5,
//! 18–21 (RX, TX), the dual timer on 10, the UART overflows on 12, Ethernet on 13.
//!
//! Two items need `unsafe` and say why where they stand: the `InterruptNumber` implementation
//! (the trait is `unsafe`: it promises valid interrupt numbers) and the volatile register access
//! of [`Timer`] (memory-mapped I/O is a raw pointer dereference). The vector table's
//! `#[unsafe(no_mangle)]`/`#[unsafe(link_section)]` and its `unsafe extern` block of handler
//! symbols are the third. The crate denies `unsafe_code`; each of these carries a local `allow`.
#![no_std]

use core::sync::atomic::{AtomicBool, Ordering};

// The runtime (reset handler, exception vectors) that this vector table completes, linked by
// whoever links the device crate, as with svd2rust PACs' `rt` feature.
use cortex_m_rt as _;

/// The frequency of the system clock that drives the core, SysTick and the APB timers \[Hz\].
pub const SYSCLK_HZ: u32 = 25_000_000;

/// Priority bits the NVIC implements: 3, as ARM's CMSIS header of the CMSDK Cortex-M4 says.
/// QEMU implements all 8; RTIC's encoding with 3 works on either (it uses the top bits).
pub const NVIC_PRIO_BITS: u8 = 3;

/// The machine's interrupts, by IRQ number.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u16)]
#[allow(
    missing_docs,
    reason = "the names are the interrupt lines of the board's documentation"
)]
pub enum Interrupt {
    UART0RX = 0,
    UART0TX = 1,
    UART1RX = 2,
    UART1TX = 3,
    UART2RX = 4,
    UART2TX = 5,
    TIMER0 = 8,
    TIMER1 = 9,
    DUALTIMER = 10,
    UARTOVF = 12,
    ETHERNET = 13,
    UART3RX = 18,
    UART3TX = 19,
    UART4RX = 20,
    UART4TX = 21,
}

// SAFETY: `number` returns the enum's discriminant, and every discriminant is an interrupt line
// of this machine (all below its 32 NVIC inputs), which is what the unsafe trait asks for.
#[allow(unsafe_code, reason = "InterruptNumber is an unsafe trait")]
unsafe impl cortex_m::interrupt::InterruptNumber for Interrupt {
    #[inline]
    fn number(self) -> u16 {
        self as u16
    }
}

pub use self::Interrupt as interrupt;

/// The interrupt part of the vector table: the handlers are weak aliases of `DefaultHandler`
/// (`device.x`) unless the program defines them (RTIC does, for the tasks it binds).
mod vectors {
    // An `extern` block declares the handler symbols, and the linker must see the table under its
    // exact name in its exact section: items Rust 2024 marks `unsafe`, that no safe form exists
    // for. The table is only data; nothing here is called from Rust.
    #![allow(
        unsafe_code,
        reason = "the vector table: extern symbols, no_mangle, link_section"
    )]

    unsafe extern "C" {
        fn UART0RX();
        fn UART0TX();
        fn UART1RX();
        fn UART1TX();
        fn UART2RX();
        fn UART2TX();
        fn TIMER0();
        fn TIMER1();
        fn DUALTIMER();
        fn UARTOVF();
        fn ETHERNET();
        fn UART3RX();
        fn UART3TX();
        fn UART4RX();
        fn UART4TX();
    }

    /// One entry: a handler, or `None` (0) for a line the board leaves unconnected.
    type Vector = Option<unsafe extern "C" fn()>;

    /// IRQ 0 to 31 (QEMU's model has 32 NVIC inputs).
    #[unsafe(link_section = ".vector_table.interrupts")]
    #[unsafe(no_mangle)]
    static __INTERRUPTS: [Vector; 32] = {
        let mut v: [Vector; 32] = [None; 32];
        v[0] = Some(UART0RX);
        v[1] = Some(UART0TX);
        v[2] = Some(UART1RX);
        v[3] = Some(UART1TX);
        v[4] = Some(UART2RX);
        v[5] = Some(UART2TX);
        v[8] = Some(TIMER0);
        v[9] = Some(TIMER1);
        v[10] = Some(DUALTIMER);
        v[12] = Some(UARTOVF);
        v[13] = Some(ETHERNET);
        v[18] = Some(UART3RX);
        v[19] = Some(UART3TX);
        v[20] = Some(UART4RX);
        v[21] = Some(UART4TX);
        v
    };
}

/// Volatile access to the 32-bit registers of one peripheral block.
mod mmio {
    /// A peripheral's register block at a fixed address of this machine's memory map.
    #[derive(Debug)]
    pub struct Block(pub(crate) usize);

    impl Block {
        /// Reads the register at byte `offset`.
        #[inline(always)]
        pub fn read(&self, offset: usize) -> u32 {
            // SAFETY: `Block`s are only made by `Timer::take` for the timers' documented,
            // word-aligned register blocks, with the documented register offsets; reading them has
            // no side effect.
            #[allow(unsafe_code, reason = "memory-mapped I/O is a raw pointer access")]
            unsafe {
                core::ptr::read_volatile((self.0 + offset) as *const u32)
            }
        }

        /// Writes the register at byte `offset`.
        #[inline(always)]
        pub fn write(&self, offset: usize, value: u32) {
            // SAFETY: as in `read`; the timer registers hold no pointer, so no value written to
            // them can break memory safety.
            #[allow(unsafe_code, reason = "memory-mapped I/O is a raw pointer access")]
            unsafe {
                core::ptr::write_volatile((self.0 + offset) as *mut u32, value)
            }
        }
    }
}

/// Which of the two CMSDK APB timers.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TimerId {
    /// TIMER0, `0x4000_0000`, IRQ 8.
    Timer0,
    /// TIMER1, `0x4000_1000`, IRQ 9.
    Timer1,
}

/// Register offsets of the CMSDK APB timer (ARM DDI 0479C, §4.4).
mod reg {
    pub const CTRL: usize = 0x00;
    pub const VALUE: usize = 0x04;
    pub const RELOAD: usize = 0x08;
    pub const INTSTATUS: usize = 0x0C;
    /// CTRL: enable.
    pub const CTRL_ENABLE: u32 = 1 << 0;
    /// CTRL: interrupt enable.
    pub const CTRL_IRQ_ENABLE: u32 = 1 << 3;
}

static TAKEN: [AtomicBool; 2] = [AtomicBool::new(false), AtomicBool::new(false)];

/// A CMSDK APB timer: a 32-bit down-counter on the system clock that reloads itself and raises
/// its interrupt each time it wraps, i.e. every `reload + 1` ticks.
#[derive(Debug)]
pub struct Timer {
    regs: mmio::Block,
    id: TimerId,
}

impl Timer {
    /// The timer, the first time it is asked for; `None` after that (one owner per timer).
    pub fn take(id: TimerId) -> Option<Self> {
        let (slot, base) = match id {
            TimerId::Timer0 => (&TAKEN[0], 0x4000_0000),
            TimerId::Timer1 => (&TAKEN[1], 0x4000_1000),
        };
        (!slot.swap(true, Ordering::AcqRel)).then_some(Self {
            regs: mmio::Block(base),
            id,
        })
    }

    /// Which timer this is.
    pub fn id(&self) -> TimerId {
        self.id
    }

    /// Its interrupt line.
    pub fn interrupt(&self) -> Interrupt {
        match self.id {
            TimerId::Timer0 => Interrupt::TIMER0,
            TimerId::Timer1 => Interrupt::TIMER1,
        }
    }

    /// Starts it with a period of `period_ticks` system-clock ticks (the counter counts down from
    /// `period_ticks − 1` to 0 and reloads), its interrupt enabled, and a cleared interrupt flag.
    pub fn start_periodic(&mut self, period_ticks: u32) {
        let reload = period_ticks.saturating_sub(1);
        self.regs.write(reg::CTRL, 0);
        self.regs.write(reg::RELOAD, reload);
        self.regs.write(reg::VALUE, reload);
        self.clear_interrupt();
        self.regs
            .write(reg::CTRL, reg::CTRL_ENABLE | reg::CTRL_IRQ_ENABLE);
    }

    /// Stops the counter and its interrupt.
    pub fn stop(&mut self) {
        self.regs.write(reg::CTRL, 0);
        self.clear_interrupt();
    }

    /// Clears the interrupt flag (the timer's own; the NVIC's pending bit follows the line).
    pub fn clear_interrupt(&mut self) {
        self.regs.write(reg::INTSTATUS, 1);
    }

    /// `true` when the timer has wrapped since the flag was last cleared: a release is pending.
    pub fn is_pending(&self) -> bool {
        self.regs.read(reg::INTSTATUS) & 1 != 0
    }

    /// The counter's current value (counts down once per system-clock tick).
    pub fn value(&self) -> u32 {
        self.regs.read(reg::VALUE)
    }

    /// The reload value the counter restarts from.
    pub fn reload(&self) -> u32 {
        self.regs.read(reg::RELOAD)
    }
}
