// Instantiates the whole NUCLEO controller store for the G474 target, so the image build checks
// it with the firmware flags before main.cpp uses it; unused members are dropped at link time.
#include "controller_store.hpp"

template class nanoservo::store::SlotStore<nanoservo::board::nucleo_g474::StoreFlash,
                                           nanoservo::board::nucleo_g474::kControllerRecordBytes>;
template class nanoservo::hal::stm32g4::FlashBank2Pages<
    nanoservo::hal::MmioBus, nanoservo::board::nucleo_g474::kStoreFirstPage,
    nanoservo::board::nucleo_g474::kStorePages>;
