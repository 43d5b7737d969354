#pragma once
// The NUCLEO-G474RE's persistent controller store: a store::SlotStore over bank 2 pages 0..3
// (0x08040000..0x08041FFF, the STORE region memory.ld reserves), two slots of two 2 KB pages.
// Bank 2 because an erase stalls fetches from its own bank and the control ISR runs from bank 1
// (hal/include/nanoservo/hal/stm32g4/flash.hpp). The record (the link runtime's controller name
// and blob) is opaque here; it gets up to 4072 bytes, above the largest blob plus 64.
#include <cstddef>

#include "nanoservo/blob/coefficient_blob.hpp"
#include "nanoservo/hal/register_bus.hpp"
#include "nanoservo/hal/stm32g4/flash_pages.hpp"
#include "nanoservo/store/flash.hpp"
#include "nanoservo/store/record_store.hpp"
#include "nanoservo/store/slot_layout.hpp"
#include "nanoservo/store/slot_store.hpp"

namespace nanoservo::board::nucleo_g474 {

inline constexpr unsigned kStoreFirstPage = 0;  // of bank 2
inline constexpr std::size_t kStorePages = 4;
using StoreFlash = hal::stm32g4::FlashBank2Pages<hal::MmioBus, kStoreFirstPage, kStorePages>;
static_assert(store::Flash<StoreFlash>);
static_assert(StoreFlash::kBaseAddress == 0x0804'0000U, "memory.ld: STORE ORIGIN");
static_assert(StoreFlash::kBytes == 8U * 1024U, "memory.ld: STORE LENGTH");

// Two pages a slot, less the slot's header and commit marker.
inline constexpr std::size_t kControllerRecordBytes =
    2 * StoreFlash::kPageBytes - store::kRecordOffset;
using NucleoControllerStore = store::SlotStore<StoreFlash, kControllerRecordBytes>;
static_assert(store::RecordStore<NucleoControllerStore>);
static_assert(NucleoControllerStore::kMaxRecordBytes >= blob::kMaxBlobBytes + 64,
              "the store must hold the largest coefficient blob plus the link's 64 bytes");
static_assert(2 * NucleoControllerStore::kPagesPerSlot == kStorePages);

}  // namespace nanoservo::board::nucleo_g474
