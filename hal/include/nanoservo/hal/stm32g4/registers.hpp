#pragma once
// STM32G474 register maps, written from the reference manual RM0440 (Rev 8): base addresses
// from the memory map (§2.2.2, Table 4), offsets from each peripheral's register map table.
// Only the registers the drivers use are named; reserved gaps are padding, and every offset is
// checked against RM0440 with a static_assert so a missing word cannot shift the map.
#include <cstddef>
#include <cstdint>

namespace nanoservo::hal::stm32g4 {

// ---- Base addresses (RM0440 Table 4) --------------------------------------------------------
inline constexpr std::uintptr_t kTim2Base = 0x4000'0000U;
inline constexpr std::uintptr_t kTim6Base = 0x4000'1000U;
inline constexpr std::uintptr_t kSpi2Base = 0x4000'3800U;
inline constexpr std::uintptr_t kUsart2Base = 0x4000'4400U;
inline constexpr std::uintptr_t kPwrBase = 0x4000'7000U;
inline constexpr std::uintptr_t kDma1Base = 0x4002'0000U;
inline constexpr std::uintptr_t kDmaMux1Base = 0x4002'0800U;
inline constexpr std::uintptr_t kRccBase = 0x4002'1000U;
inline constexpr std::uintptr_t kFlashBase = 0x4002'2000U;
inline constexpr std::uintptr_t kGpioABase = 0x4800'0000U;
inline constexpr std::uintptr_t kGpioBBase = 0x4800'0400U;
inline constexpr std::uintptr_t kGpioCBase = 0x4800'0800U;

// ---- RCC (RM0440 §7.4) ----------------------------------------------------------------------
struct RccLayout {
  std::uint32_t cr, icscr, cfgr, pllcfgr, reserved0[2], cier, cifr, cicr, reserved1;
  std::uint32_t ahb1rstr, ahb2rstr, ahb3rstr, reserved2, apb1rstr1, apb1rstr2, apb2rstr, reserved3;
  std::uint32_t ahb1enr, ahb2enr, ahb3enr, reserved4, apb1enr1, apb1enr2, apb2enr;
};
static_assert(offsetof(RccLayout, cfgr) == 0x08);
static_assert(offsetof(RccLayout, pllcfgr) == 0x0C);
static_assert(offsetof(RccLayout, cier) == 0x18);
static_assert(offsetof(RccLayout, ahb1rstr) == 0x28);
static_assert(offsetof(RccLayout, apb1rstr1) == 0x38);
static_assert(offsetof(RccLayout, ahb1enr) == 0x48);
static_assert(offsetof(RccLayout, ahb2enr) == 0x4C);
static_assert(offsetof(RccLayout, apb1enr1) == 0x58);
static_assert(offsetof(RccLayout, apb2enr) == 0x60);
namespace rcc {
inline constexpr std::uintptr_t kCr = kRccBase + offsetof(RccLayout, cr);
inline constexpr std::uintptr_t kCfgr = kRccBase + offsetof(RccLayout, cfgr);
inline constexpr std::uintptr_t kPllCfgr = kRccBase + offsetof(RccLayout, pllcfgr);
inline constexpr std::uintptr_t kAhb1Enr = kRccBase + offsetof(RccLayout, ahb1enr);
inline constexpr std::uintptr_t kAhb2Enr = kRccBase + offsetof(RccLayout, ahb2enr);
inline constexpr std::uintptr_t kApb1Enr1 = kRccBase + offsetof(RccLayout, apb1enr1);
inline constexpr std::uintptr_t kApb2Enr = kRccBase + offsetof(RccLayout, apb2enr);
inline constexpr std::uint32_t kCrHsiOn = 1U << 8;
inline constexpr std::uint32_t kCrHsiRdy = 1U << 10;
inline constexpr std::uint32_t kCrPllOn = 1U << 24;
inline constexpr std::uint32_t kCrPllRdy = 1U << 25;
inline constexpr std::uint32_t kCfgrSwMask = 0x3U;
inline constexpr std::uint32_t kCfgrSwPll = 0x3U;
inline constexpr std::uint32_t kCfgrSwsMask = 0x3U << 2;
inline constexpr std::uint32_t kCfgrSwsPll = 0x3U << 2;
inline constexpr std::uint32_t kCfgrHpreMask = 0xFU << 4;
inline constexpr std::uint32_t kCfgrHpreDiv2 = 0x8U << 4;
inline constexpr std::uint32_t kCfgrPpre1Mask = 0x7U << 8;
inline constexpr std::uint32_t kCfgrPpre2Mask = 0x7U << 11;
inline constexpr std::uint32_t kPllSrcHsi16 = 0x2U;
inline constexpr unsigned kPllMShift = 4;  // PLLM = M - 1
inline constexpr unsigned kPllNShift = 8;  // PLLN = N (8..127)
inline constexpr std::uint32_t kPllREn = 1U << 24;
inline constexpr unsigned kPllRShift = 25;  // 00: /2
inline constexpr std::uint32_t kAhb1Dma1En = 1U << 0;
inline constexpr std::uint32_t kAhb1DmaMux1En = 1U << 2;
inline constexpr std::uint32_t kAhb2GpioAEn = 1U << 0;
inline constexpr std::uint32_t kAhb2GpioBEn = 1U << 1;
inline constexpr std::uint32_t kAhb2GpioCEn = 1U << 2;
inline constexpr std::uint32_t kApb1Tim2En = 1U << 0;
inline constexpr std::uint32_t kApb1Tim6En = 1U << 4;
inline constexpr std::uint32_t kApb1Spi2En = 1U << 14;
inline constexpr std::uint32_t kApb1Usart2En = 1U << 17;
inline constexpr std::uint32_t kApb1PwrEn = 1U << 28;
}  // namespace rcc

// ---- FLASH (RM0440 §3.7) --------------------------------------------------------------------
struct FlashLayout {
  std::uint32_t acr, pdkeyr, keyr, optkeyr, sr, cr, eccr, reserved0, optr;
};
static_assert(offsetof(FlashLayout, keyr) == 0x08);
static_assert(offsetof(FlashLayout, sr) == 0x10);
static_assert(offsetof(FlashLayout, cr) == 0x14);
static_assert(offsetof(FlashLayout, eccr) == 0x18);
static_assert(offsetof(FlashLayout, optr) == 0x20);
namespace flash {
inline constexpr std::uintptr_t kAcr = kFlashBase + offsetof(FlashLayout, acr);
inline constexpr std::uintptr_t kKeyr = kFlashBase + offsetof(FlashLayout, keyr);
inline constexpr std::uintptr_t kSr = kFlashBase + offsetof(FlashLayout, sr);
inline constexpr std::uintptr_t kCr = kFlashBase + offsetof(FlashLayout, cr);
inline constexpr std::uintptr_t kEccr = kFlashBase + offsetof(FlashLayout, eccr);
inline constexpr std::uintptr_t kOptr = kFlashBase + offsetof(FlashLayout, optr);
inline constexpr std::uint32_t kAcrLatencyMask = 0xFU;
inline constexpr std::uint32_t kAcrPrefetchEnable = 1U << 8;
inline constexpr std::uint32_t kAcrICacheEnable = 1U << 9;
inline constexpr std::uint32_t kAcrDCacheEnable = 1U << 10;
inline constexpr std::uint32_t kAcrDCacheReset = 1U << 12;  // writable only with DCEN = 0
// FLASH_KEYR: KEY1 then KEY2 clears CR.LOCK; any other write locks CR until the next reset.
inline constexpr std::uint32_t kKey1 = 0x4567'0123U;
inline constexpr std::uint32_t kKey2 = 0xCDEF'89ABU;
inline constexpr std::uint32_t kSrEop = 1U << 0;
inline constexpr std::uint32_t kSrOperr = 1U << 1;
inline constexpr std::uint32_t kSrProgerr = 1U << 3;  // target double word not erased
inline constexpr std::uint32_t kSrWrperr = 1U << 4;   // write-protected page
inline constexpr std::uint32_t kSrPgaerr = 1U << 5;   // not a 64-bit aligned double word
inline constexpr std::uint32_t kSrSizerr = 1U << 6;   // not a 32-bit access
inline constexpr std::uint32_t kSrPgserr = 1U << 7;   // wrong programming sequence
inline constexpr std::uint32_t kSrMiserr = 1U << 8;   // fast programming data miss
inline constexpr std::uint32_t kSrFasterr = 1U << 9;  // fast programming
inline constexpr std::uint32_t kSrRderr = 1U << 14;   // PCROP read
inline constexpr std::uint32_t kSrOptverr = 1U << 15;
inline constexpr std::uint32_t kSrBsy = 1U << 16;
// Every error flag of FLASH_SR; each is cleared by writing 1 to it.
inline constexpr std::uint32_t kSrErrors = kSrOperr | kSrProgerr | kSrWrperr | kSrPgaerr |
                                           kSrSizerr | kSrPgserr | kSrMiserr | kSrFasterr |
                                           kSrRderr | kSrOptverr;
inline constexpr std::uint32_t kCrPg = 1U << 0;
inline constexpr std::uint32_t kCrPer = 1U << 1;
inline constexpr std::uint32_t kCrMer1 = 1U << 2;
inline constexpr unsigned kCrPnbShift = 3;  // PNB[6:0]: page within the bank (dual-bank mode)
inline constexpr std::uint32_t kCrPnbMask = 0x7FU << kCrPnbShift;
inline constexpr std::uint32_t kCrBker = 1U << 11;  // 1: the page erase is in bank 2
inline constexpr std::uint32_t kCrMer2 = 1U << 15;
inline constexpr std::uint32_t kCrStrt = 1U << 16;
inline constexpr std::uint32_t kCrLock = 1U << 31;
inline constexpr std::uint32_t kEccrEccd = 1U << 31;     // two-bit error detected (raises the NMI)
inline constexpr std::uint32_t kEccrEccc = 1U << 30;     // one-bit error corrected
inline constexpr std::uint32_t kEccrBkEcc = 1U << 21;    // the error is in bank 2
inline constexpr std::uint32_t kEccrSysfEcc = 1U << 22;  // the error is in system flash
inline constexpr std::uint32_t kOptrDbank = 1U << 22;    // 1: two banks of 256 KB, 2 KB pages
}  // namespace flash

// ---- PWR (RM0440 §6.4) ----------------------------------------------------------------------
struct PwrLayout {
  std::uint32_t cr1, cr2, cr3, cr4, sr1, sr2, scr, reserved0;
  std::uint32_t pucra, pdcra, pucrb, pdcrb, pucrc, pdcrc, pucrd, pdcrd;
  std::uint32_t pucre, pdcre, pucrf, pdcrf, pucrg, pdcrg, reserved1[10];
  std::uint32_t cr5;
};
static_assert(offsetof(PwrLayout, sr2) == 0x14);
static_assert(offsetof(PwrLayout, pucra) == 0x20);
static_assert(offsetof(PwrLayout, pdcrg) == 0x54);
static_assert(offsetof(PwrLayout, cr5) == 0x80);
namespace pwr {
inline constexpr std::uintptr_t kCr1 = kPwrBase + offsetof(PwrLayout, cr1);
inline constexpr std::uintptr_t kSr2 = kPwrBase + offsetof(PwrLayout, sr2);
inline constexpr std::uintptr_t kCr5 = kPwrBase + offsetof(PwrLayout, cr5);
inline constexpr std::uint32_t kCr1VosMask = 0x3U << 9;
inline constexpr std::uint32_t kCr1VosRange1 = 0x1U << 9;
inline constexpr std::uint32_t kSr2VosF = 1U << 10;   // regulator still changing
inline constexpr std::uint32_t kCr5R1Mode = 1U << 8;  // 1: range 1 normal, 0: range 1 boost
}  // namespace pwr

// ---- GPIO (RM0440 §9.4) ---------------------------------------------------------------------
struct GpioLayout {
  std::uint32_t moder, otyper, ospeedr, pupdr, idr, odr, bsrr, lckr, afrl, afrh, brr;
};
static_assert(offsetof(GpioLayout, idr) == 0x10);
static_assert(offsetof(GpioLayout, bsrr) == 0x18);
static_assert(offsetof(GpioLayout, afrl) == 0x20);
static_assert(offsetof(GpioLayout, afrh) == 0x24);
static_assert(offsetof(GpioLayout, brr) == 0x28);

// ---- General-purpose and basic timers (RM0440 §29.6 TIM2..5, §31.4 TIM6/7) ------------------
struct TimLayout {
  std::uint32_t cr1, cr2, smcr, dier, sr, egr, ccmr1, ccmr2, ccer, cnt, psc, arr, reserved0;
  std::uint32_t ccr1, ccr2, ccr3, ccr4, reserved1[5], ecr, tisel, af1, af2;
};
static_assert(offsetof(TimLayout, sr) == 0x10);
static_assert(offsetof(TimLayout, ccmr1) == 0x18);
static_assert(offsetof(TimLayout, ccer) == 0x20);
static_assert(offsetof(TimLayout, cnt) == 0x24);
static_assert(offsetof(TimLayout, arr) == 0x2C);
static_assert(offsetof(TimLayout, ccr1) == 0x34);
static_assert(offsetof(TimLayout, ecr) == 0x58);
static_assert(offsetof(TimLayout, tisel) == 0x5C);
static_assert(offsetof(TimLayout, af1) == 0x60);
namespace tim {
inline constexpr std::uintptr_t kCr1 = offsetof(TimLayout, cr1);
inline constexpr std::uintptr_t kSmcr = offsetof(TimLayout, smcr);
inline constexpr std::uintptr_t kDier = offsetof(TimLayout, dier);
inline constexpr std::uintptr_t kSr = offsetof(TimLayout, sr);
inline constexpr std::uintptr_t kEgr = offsetof(TimLayout, egr);
inline constexpr std::uintptr_t kCcmr1 = offsetof(TimLayout, ccmr1);
inline constexpr std::uintptr_t kCcer = offsetof(TimLayout, ccer);
inline constexpr std::uintptr_t kCnt = offsetof(TimLayout, cnt);
inline constexpr std::uintptr_t kPsc = offsetof(TimLayout, psc);
inline constexpr std::uintptr_t kArr = offsetof(TimLayout, arr);
inline constexpr std::uintptr_t kEcr = offsetof(TimLayout, ecr);
inline constexpr std::uintptr_t kAf1 = offsetof(TimLayout, af1);
inline constexpr std::uint32_t kCr1Cen = 1U << 0;
inline constexpr std::uint32_t kCr1Urs = 1U << 2;  // only overflow raises the update interrupt
inline constexpr std::uint32_t kDierUie = 1U << 0;
inline constexpr std::uint32_t kSrUif = 1U << 0;
inline constexpr std::uint32_t kSrIdxf = 1U << 20;   // index event (encoder mode)
inline constexpr std::uint32_t kSrIerrf = 1U << 22;  // index error
inline constexpr std::uint32_t kSrTerrf = 1U << 23;  // transition error (A and B both moved)
inline constexpr std::uint32_t kEgrUg = 1U << 0;
inline constexpr std::uint32_t kSmcrSmsEncoderX4 = 0x3U;  // SMS = 0011: count on TI1 and TI2
inline constexpr unsigned kSmcrEtfShift = 8;              // ETR (index) input filter
inline constexpr std::uint32_t kCcmr1Cc1sTi1 = 0x1U << 0;
inline constexpr std::uint32_t kCcmr1Cc2sTi2 = 0x1U << 8;
inline constexpr unsigned kCcmr1Ic1fShift = 4;
inline constexpr unsigned kCcmr1Ic2fShift = 12;
inline constexpr std::uint32_t kEcrIndexEnable = 1U << 0;
inline constexpr std::uint32_t kEcrIndexBothDirections = 0x0U << 1;  // IDIR = 00
inline constexpr std::uint32_t kEcrIndexPositionAll = 0x0U << 6;     // IPOS: reset when A=B=0
}  // namespace tim

// ---- SPI (RM0440 §39.6) ---------------------------------------------------------------------
struct SpiLayout {
  std::uint32_t cr1, cr2, sr, dr, crcpr, rxcrcr, txcrcr, i2scfgr, i2spr;
};
static_assert(offsetof(SpiLayout, sr) == 0x08);
static_assert(offsetof(SpiLayout, dr) == 0x0C);
static_assert(offsetof(SpiLayout, i2spr) == 0x20);
namespace spi {
inline constexpr std::uintptr_t kCr1 = offsetof(SpiLayout, cr1);
inline constexpr std::uintptr_t kCr2 = offsetof(SpiLayout, cr2);
inline constexpr std::uintptr_t kSr = offsetof(SpiLayout, sr);
inline constexpr std::uintptr_t kDr = offsetof(SpiLayout, dr);
inline constexpr std::uint32_t kCr1Cpha = 1U << 0;
inline constexpr std::uint32_t kCr1Cpol = 1U << 1;
inline constexpr std::uint32_t kCr1Mstr = 1U << 2;
inline constexpr unsigned kCr1BrShift = 3;  // baud rate f_PCLK / 2^(BR+1)
inline constexpr std::uint32_t kCr1Spe = 1U << 6;
inline constexpr std::uint32_t kCr1Ssi = 1U << 8;
inline constexpr std::uint32_t kCr1Ssm = 1U << 9;
inline constexpr std::uint32_t kCr1BidiOe = 1U << 14;
inline constexpr std::uint32_t kCr1BidiMode = 1U << 15;
inline constexpr unsigned kCr2DsShift = 8;  // data size - 1
inline constexpr std::uint32_t kSrTxe = 1U << 1;
inline constexpr std::uint32_t kSrBsy = 1U << 7;
inline constexpr std::uint32_t kSrFtlvlMask = 0x3U << 11;
}  // namespace spi

// ---- USART (RM0440 §37.8) -------------------------------------------------------------------
struct UsartLayout {
  std::uint32_t cr1, cr2, cr3, brr, gtpr, rtor, rqr, isr, icr, rdr, tdr, presc;
};
static_assert(offsetof(UsartLayout, brr) == 0x0C);
static_assert(offsetof(UsartLayout, isr) == 0x1C);
static_assert(offsetof(UsartLayout, icr) == 0x20);
static_assert(offsetof(UsartLayout, rdr) == 0x24);
static_assert(offsetof(UsartLayout, tdr) == 0x28);
static_assert(offsetof(UsartLayout, presc) == 0x2C);
namespace usart {
inline constexpr std::uintptr_t kCr1 = offsetof(UsartLayout, cr1);
inline constexpr std::uintptr_t kCr3 = offsetof(UsartLayout, cr3);
inline constexpr std::uintptr_t kBrr = offsetof(UsartLayout, brr);
inline constexpr std::uintptr_t kIsr = offsetof(UsartLayout, isr);
inline constexpr std::uintptr_t kIcr = offsetof(UsartLayout, icr);
inline constexpr std::uintptr_t kRdr = offsetof(UsartLayout, rdr);
inline constexpr std::uintptr_t kTdr = offsetof(UsartLayout, tdr);
inline constexpr std::uint32_t kCr1Ue = 1U << 0;
inline constexpr std::uint32_t kCr1Re = 1U << 2;
inline constexpr std::uint32_t kCr1Te = 1U << 3;
inline constexpr std::uint32_t kCr3Dmar = 1U << 6;
inline constexpr std::uint32_t kCr3Dmat = 1U << 7;
// Reception errors in USART_ISR; USART_ICR clears each with a 1 in the same bit (PECF, FECF,
// NECF, ORECF).
inline constexpr std::uint32_t kIsrPe = 1U << 0;
inline constexpr std::uint32_t kIsrFe = 1U << 1;
inline constexpr std::uint32_t kIsrNe = 1U << 2;
inline constexpr std::uint32_t kIsrOre = 1U << 3;
inline constexpr std::uint32_t kIsrTxe = 1U << 7;
}  // namespace usart

// ---- DMA and DMAMUX (RM0440 §12.6, §13.6) ---------------------------------------------------
struct DmaChannelLayout {
  std::uint32_t ccr, cndtr, cpar, cmar, reserved;
};
static_assert(sizeof(DmaChannelLayout) == 0x14);
namespace dma {
// Channel n (1-based) registers start at 0x08 + 0x14 (n - 1).
constexpr std::uintptr_t channel_base(std::uintptr_t dma_base, unsigned channel) {
  return dma_base + 0x08U + 0x14U * (channel - 1U);
}
inline constexpr std::uintptr_t kIsr = 0x00U;
inline constexpr std::uintptr_t kIfcr = 0x04U;
inline constexpr std::uintptr_t kCcr = offsetof(DmaChannelLayout, ccr);
inline constexpr std::uintptr_t kCndtr = offsetof(DmaChannelLayout, cndtr);
inline constexpr std::uintptr_t kCpar = offsetof(DmaChannelLayout, cpar);
inline constexpr std::uintptr_t kCmar = offsetof(DmaChannelLayout, cmar);
inline constexpr std::uint32_t kCcrEn = 1U << 0;
inline constexpr std::uint32_t kCcrDirMemoryToPeripheral = 1U << 4;
inline constexpr std::uint32_t kCcrCirc = 1U << 5;
inline constexpr std::uint32_t kCcrMinc = 1U << 7;
inline constexpr std::uint32_t kCcrPriorityLow = 0x0U << 12;
inline constexpr std::uint32_t kCcrPriorityMedium = 0x1U << 12;
// Channel n's flags in DMA_ISR, cleared by a 1 at the same bit in DMA_IFCR: GIF, TCIF, HTIF,
// TEIF at bits 4 (n - 1) + 0..3.
constexpr std::uint32_t transfer_complete_flag(unsigned channel) {
  return 0x2U << (4U * (channel - 1U));
}
constexpr std::uint32_t half_transfer_flag(unsigned channel) {
  return 0x4U << (4U * (channel - 1U));
}
// Clear all flags of channel n in IFCR.
constexpr std::uint32_t clear_all_flags(unsigned channel) {
  return 0xFU << (4U * (channel - 1U));
}
}  // namespace dma
static_assert(dma::channel_base(kDma1Base, 1) == 0x4002'0008U);
static_assert(dma::channel_base(kDma1Base, 2) == 0x4002'001CU);
namespace dmamux {
// DMAMUX1 channel 0..7 feed DMA1 channels 1..8 (RM0440 §13.3.2).
constexpr std::uintptr_t channel_config(unsigned dma1_channel) {
  return kDmaMux1Base + 4U * (dma1_channel - 1U);
}
inline constexpr std::uint32_t kRequestUsart2Rx = 26;  // RM0440 Table 91
inline constexpr std::uint32_t kRequestUsart2Tx = 27;
}  // namespace dmamux

// ---- Interrupt numbers (RM0440 Table 97) ----------------------------------------------------
inline constexpr unsigned kIrqTim2 = 28;
inline constexpr unsigned kIrqUsart2 = 38;
inline constexpr unsigned kIrqTim6Dac = 54;
inline constexpr unsigned kInterruptCount = 102;
inline constexpr unsigned kNvicPriorityBits = 4;

}  // namespace nanoservo::hal::stm32g4
