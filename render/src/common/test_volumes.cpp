#include "volio/test_volumes.h"

#include <cmath>
#include <functional>

namespace volio::render {

namespace {

template <class T>
void store(Volume& v, std::size_t i, double rho) {
    T* p = reinterpret_cast<T*>(v.frames[0].data());
    if constexpr (std::is_floating_point_v<T>) {
        p[i] = static_cast<T>(rho);
    } else {
        const auto [lo, hi] = natural_range(v.spec.type);
        p[i] = static_cast<T>(std::llround(lo + std::clamp(rho, 0.0, 1.0) * (hi - lo)));
    }
}

Volume sample(std::uint32_t n, SampleType type, const std::function<double(double, double, double)>& rho) {
    Spec s;
    s.dims = {n, n, n};
    s.type = type;
    s.reset_ranges();
    if (is_float(type)) s.channels[0].range = {0.0, 1.0};
    Volume v = Volume::allocate(s);
    const double h = n > 1 ? 2.0 / (n - 1) : 0.0;
    std::size_t i = 0;
    for (std::uint32_t k = 0; k < n; ++k)
        for (std::uint32_t j = 0; j < n; ++j)
            for (std::uint32_t x = 0; x < n; ++x, ++i) {
                const double r = rho(-1 + x * h, -1 + j * h, -1 + k * h);
                switch (type) {
                    case SampleType::u8: store<std::uint8_t>(v, i, r); break;
                    case SampleType::i8: store<std::int8_t>(v, i, r); break;
                    case SampleType::u16: store<std::uint16_t>(v, i, r); break;
                    case SampleType::i16: store<std::int16_t>(v, i, r); break;
                    case SampleType::u32: store<std::uint32_t>(v, i, r); break;
                    case SampleType::i32: store<std::int32_t>(v, i, r); break;
                    case SampleType::f32: store<float>(v, i, r); break;
                    case SampleType::f64: store<double>(v, i, r); break;
                }
            }
    return v;
}

NamedWidget peak(float pos, float bottom, float opacity) {
    Peak p;
    p.pos = pos;
    p.top = 0;
    p.bottom = bottom;
    p.opacity = opacity;
    return {"peak", p};
}

}  // namespace

Volume marschner_lobb(std::uint32_t n, double fm, double alpha, SampleType type) {
    return sample(n, type, [fm, alpha](double x, double y, double z) {
        const double r = std::sqrt(x * x + y * y);
        const double rr = std::cos(2 * M_PI * fm * std::cos(M_PI * r / 2));
        return (1 - std::sin(M_PI * z / 2) + alpha * (1 + rr)) / (2 * (1 + alpha));
    });
}

Volume gaussian_blob(std::uint32_t n, SampleType type) {
    return sample(n, type, [](double x, double y, double z) {
        const double s = 0.35;
        return std::exp(-(x * x + y * y + z * z) / (2 * s * s));
    });
}

TransferFunction marschner_lobb_tf() {
    TransferFunction tf;
    tf.name = "marschner-lobb";
    tf.colors = {{0.0f, {0.1f, 0.3f, 1.0f}}, {0.5f, {1.0f, 1.0f, 0.9f}}, {1.0f, {1.0f, 0.3f, 0.1f}}};
    tf.widgets = {peak(0.5f, 0.3f, 0.6f)};
    return tf;
}

TransferFunction steep_tf() {
    TransferFunction tf = marschner_lobb_tf();
    tf.name = "steep";
    tf.widgets = {peak(0.5f, 0.04f, 0.9f)};
    return tf;
}

TransferFunction blob_tf() {
    TransferFunction tf;
    tf.name = "blob";
    tf.colors = {{0.0f, {0.1f, 0.2f, 1.0f}}, {1.0f, {1.0f, 0.9f, 0.2f}}};
    Ramp r;
    r.pos = 0.5f;
    r.width = 0.8f;
    r.opacity = 0.15f;
    tf.widgets = {{"ramp", r}};
    return tf;
}

}  // namespace volio::render
