// .vtf transfer-function files (Virvo's vvTransFunc::save/load): the widget
// lines of tf/virvo_widgets.h, one per line. The public API is volio/tf_io.h;
// this header holds what the text XVF reader shares with it.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string_view>
#include <vector>

#include "tf/virvo_widgets.h"

namespace volio::vtf {

// A .vtf file larger than this is refused (a TF is a few lines).
inline constexpr std::uint64_t kMaxFileBytes = std::uint64_t{16} << 20;
// No line of a widget text may be longer (text XVF headers too).
inline constexpr std::size_t kMaxLineBytes = std::size_t{64} << 10;

// Lines of an in-memory text, as a cursor for WidgetParser.
class TextLines final : public virvo_tf::LineCursor {
public:
    struct Line {
        std::size_t offset = 0, size = 0;  // without the '\n' (and a '\r' before it)
    };
    // Splits `text`; returns the index of the first line longer than
    // kMaxLineBytes, or nullopt when every line is short enough.
    std::optional<std::size_t> split(std::string_view text);
    std::optional<std::string_view> peek(std::size_t k) override;
    std::size_t size() const { return lines_.size(); }
    const Line& line(std::size_t i) const { return lines_[i]; }
    std::string_view text(std::size_t i) const { return text_.substr(lines_[i].offset, lines_[i].size); }
    void seek(std::size_t i) { current_ = i; }

private:
    std::string_view text_;
    std::vector<Line> lines_;
    std::size_t current_ = 0;
};

}  // namespace volio::vtf
