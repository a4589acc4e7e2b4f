#include <limits>

#include "volio/volume.h"

namespace volio {

std::size_t sample_size(SampleType t) {
    switch (t) {
        case SampleType::u8:
        case SampleType::i8: return 1;
        case SampleType::u16:
        case SampleType::i16: return 2;
        case SampleType::u32:
        case SampleType::i32:
        case SampleType::f32: return 4;
        case SampleType::f64: return 8;
    }
    return 1;
}

const char* sample_type_name(SampleType t) {
    switch (t) {
        case SampleType::u8: return "uint8";
        case SampleType::i8: return "int8";
        case SampleType::u16: return "uint16";
        case SampleType::i16: return "int16";
        case SampleType::u32: return "uint32";
        case SampleType::i32: return "int32";
        case SampleType::f32: return "float32";
        case SampleType::f64: return "float64";
    }
    return "uint8";
}

std::optional<SampleType> parse_sample_type(std::string_view s) {
    struct Alias { std::string_view name; SampleType type; };
    static constexpr Alias aliases[] = {
        {"uint8", SampleType::u8},   {"u8", SampleType::u8},     {"uchar", SampleType::u8},
        {"int8", SampleType::i8},    {"i8", SampleType::i8},     {"char", SampleType::i8},
        {"uint16", SampleType::u16}, {"u16", SampleType::u16},   {"ushort", SampleType::u16},
        {"int16", SampleType::i16},  {"i16", SampleType::i16},   {"short", SampleType::i16},
        {"uint32", SampleType::u32}, {"u32", SampleType::u32},   {"uint", SampleType::u32},
        {"int32", SampleType::i32},  {"i32", SampleType::i32},   {"int", SampleType::i32},
        {"float32", SampleType::f32}, {"f32", SampleType::f32},  {"float", SampleType::f32},
        {"float64", SampleType::f64}, {"f64", SampleType::f64},  {"double", SampleType::f64},
    };
    for (const auto& a : aliases)
        if (a.name == s) return a.type;
    return std::nullopt;
}

bool is_float(SampleType t) { return t == SampleType::f32 || t == SampleType::f64; }

bool is_signed(SampleType t) {
    return t == SampleType::i8 || t == SampleType::i16 || t == SampleType::i32 || is_float(t);
}

std::pair<double, double> natural_range(SampleType t) {
    switch (t) {
        case SampleType::u8: return {0.0, 255.0};
        case SampleType::i8: return {-128.0, 127.0};
        case SampleType::u16: return {0.0, 65535.0};
        case SampleType::i16: return {-32768.0, 32767.0};
        case SampleType::u32: return {0.0, 4294967295.0};
        case SampleType::i32: return {-2147483648.0, 2147483647.0};
        case SampleType::f32:
        case SampleType::f64: return {0.0, 1.0};
    }
    return {0.0, 1.0};
}

}  // namespace volio
