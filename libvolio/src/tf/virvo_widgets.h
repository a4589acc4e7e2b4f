// Virvo's transfer-function widget lines (text XVF headers and .vtf files)
// onto and from the volio TF model, per spec/TF.md §4 and spec/XVF-text.md.
//
//   TF_COLOR   name x y z r g b
//   TF_PYRAMID name x y z bw bh bd tw th td r g b own opacity
//   TF_BELL    name x y z w h d r g b own opacity
//   TF_SKIP    name x y z w h d
//   TF_CUSTOM  name w h d n        then n lines "opacity x y z" (Virvo's writer)
//   TF_CUSTOM  name n w h d        (the order Virvo's XVF reader expects; accepted)
//
// What Virvo's fields cannot hold travels in comment lines that Virvo skips:
//   # volio: interpolation hsv discrete N        the TF's settings
//   # volio: ramp pos P width W ascending 1 opacity O   the next TF_PYRAMID is this ramp
//   # volio: bell peak P                         the next TF_BELL's exact peak
//   # volio: custom pos P                        the next TF_CUSTOM's position
// No format knowledge here beyond the lines themselves.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "volio/tf.h"

namespace volio::virvo_tf {

// Shortest text that reads back as the same value (std::to_chars).
std::string format_float(float v);
std::string format_double(double v);

// Whitespace-separated tokens of a line (every byte <= 0x20 separates).
std::vector<std::string_view> split_tokens(std::string_view line);
// The line without a '#' comment.
std::string_view strip_comment(std::string_view line);
// Virvo's tokenizer's idea of a number: every byte a digit, '.', '+', '-', 'e' or 'E'.
bool looks_numeric(std::string_view token);
// "TF_COLOR", "tf_bell" ... (case-insensitive); also TF_CUSTOM_2D and TF_MAP,
// which Virvo never saves: parse() reports them as unsupported.
bool is_widget_keyword(std::string_view word);
// A comment line that carries volio's settings or a hint ("# volio: ...").
bool is_volio_comment(std::string_view line);
// Float fields: what std::from_chars reads, plus a leading '+'; finite only.
std::optional<float> parse_f32(std::string_view token);
std::optional<double> parse_f64(std::string_view token);

// Lines of text with look-ahead (a TF_CUSTOM's point lines follow it).
class LineCursor {
public:
    virtual ~LineCursor() = default;
    // The k-th line from the current one (0 = current), without its line end;
    // nullopt when there is none. The view lives until the next call.
    virtual std::optional<std::string_view> peek(std::size_t k) = 0;
};

struct ParseNote {
    std::string code;       // "extra-fields", "unsorted-points", "stale-hint" ...
    std::size_t line = 0;   // lines after the current one (0 = the widget's own line)
    std::string message;
};

// Reads widget, settings and hint lines into transfer functions. One parser
// per text: a hint comment applies to the widget line right after it.
class WidgetParser {
public:
    // A comment line (the text from '#'). Returns true when it was a volio line
    // (settings applied to `tf`, or a hint kept for the next widget).
    bool comment(std::string_view line, TransferFunction& tf, std::vector<ParseNote>& notes);
    // Parses the widget whose keyword starts cursor.peek(0) and appends it to
    // `tf`. Returns the number of lines it used (>= 1), or sets `error`.
    std::size_t parse(LineCursor& cursor, TransferFunction& tf, std::vector<ParseNote>& notes,
                      std::string& error);
    // Any other line: a pending hint no longer applies.
    void other_line() { hint_.clear(); }

private:
    std::vector<std::string> hint_;  // tokens after "# volio:" of a widget hint
};

// The domain a TF's ramps are written for: a ramp becomes a pyramid whose
// plateau reaches past [lo, hi].
struct Domain {
    double lo = 0.0, hi = 1.0;
};

// The TF as Virvo widget lines, each ending in '\n': the settings comment (when
// a setting differs from its default), colour pins, then the widgets in model
// order (with hint comments where Virvo's fields cannot hold the exact value).
// A lookup-table TF has no widget lines: the caller refuses it (is_table()).
std::string format_widgets(const TransferFunction& tf, Domain domain = {});

// `s` in single quotes, at most 40 bytes of it, other than printable ASCII as \xNN.
std::string quoted(std::string_view s);

// A name as one token: empty -> UNNAMED, whitespace and '#' -> '_'.
std::string widget_token(const std::string& name);

}  // namespace volio::virvo_tf
