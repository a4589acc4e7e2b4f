// Calls f(T{}) with the C++ type of a SampleType.
#pragma once

#include <cstdint>

#include "volio/volume.h"

namespace volio {

template <class F>
decltype(auto) visit_sample_type(SampleType t, F&& f) {
    switch (t) {
        case SampleType::u8: return f(std::uint8_t{});
        case SampleType::i8: return f(std::int8_t{});
        case SampleType::u16: return f(std::uint16_t{});
        case SampleType::i16: return f(std::int16_t{});
        case SampleType::u32: return f(std::uint32_t{});
        case SampleType::i32: return f(std::int32_t{});
        case SampleType::f32: return f(float{});
        case SampleType::f64: return f(double{});
    }
    return f(std::uint8_t{});
}

}  // namespace volio
