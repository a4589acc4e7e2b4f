// Runs the examples of README.md and converters/USAGE.md and compares what they
// print with what the documents show, so that the documents cannot go stale.
//
// The format (README.md "Examples in these documents" says the same):
// - An example is a fenced code block whose first line starts with "$ ". Each
//   "$ COMMAND" line is run by /bin/sh in a fresh folder holding a copy of samples/
//   (one folder per block, so a block's commands see each other's files); the lines
//   up to the next "$ " line are what it prints, stdout and stderr together as a
//   terminal shows them.
// - "$ echo $?" shows the exit status of the command before it. A command that
//   exits non-zero must be followed by one.
// - "…" (U+2026) in a shown line stands for any text within that line (timings,
//   paths); a line that is "…" alone stands for any number of lines.
// - The comment line "<!-- example: needs ../shared/corpus -->" right before a
//   block runs it only where the shared corpus exists (the folder is set up so that
//   ../shared/corpus names it).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "test_support.h"

namespace volio::test {
namespace {

namespace fs = std::filesystem;

const std::string kEllipsis = "\xE2\x80\xA6";  // "…"
const std::string kNeedsCorpus = "<!-- example: needs ../shared/corpus -->";

struct Step {
    std::string command;
    std::size_t line = 0;  // 1-based, in the document
    std::vector<std::string> shown;
};

struct Block {
    std::size_t line = 0;
    bool needs_corpus = false;
    std::vector<Step> steps;
};

std::vector<std::string> split_lines(const std::string& text) {
    std::vector<std::string> lines;
    std::string line;
    std::istringstream in(text);
    while (std::getline(in, line)) lines.push_back(line);
    return lines;
}

std::string trim(const std::string& s) {
    const auto a = s.find_first_not_of(" \t");
    if (a == std::string::npos) return "";
    return s.substr(a, s.find_last_not_of(" \t") - a + 1);
}

std::vector<Block> example_blocks(const std::vector<std::string>& doc) {
    std::vector<Block> blocks;
    for (std::size_t i = 0; i < doc.size(); ++i) {
        if (!trim(doc[i]).starts_with("```")) continue;
        const std::size_t open = i;
        std::size_t end = open + 1;
        while (end < doc.size() && !trim(doc[end]).starts_with("```")) ++end;
        i = end;  // past the closing fence
        if (open + 1 >= end || !doc[open + 1].starts_with("$ ")) continue;
        Block b;
        b.line = open + 1;
        std::size_t prev = open;
        while (prev > 0 && trim(doc[prev - 1]).empty()) --prev;
        b.needs_corpus = prev > 0 && trim(doc[prev - 1]) == kNeedsCorpus;
        for (std::size_t k = open + 1; k < end; ++k) {
            if (doc[k].starts_with("$ ")) b.steps.push_back({doc[k].substr(2), k + 1, {}});
            else b.steps.back().shown.push_back(doc[k]);
        }
        blocks.push_back(std::move(b));
    }
    return blocks;
}

// `pattern` with "…" matching any run of characters.
bool line_matches(std::string_view pattern, std::string_view text) {
    const auto star = pattern.find(kEllipsis);
    if (star == std::string_view::npos) return pattern == text;
    const std::string_view head = pattern.substr(0, star), rest = pattern.substr(star + kEllipsis.size());
    if (!text.starts_with(head)) return false;
    for (std::size_t k = head.size(); k <= text.size(); ++k)
        if (line_matches(rest, text.substr(k))) return true;
    return false;
}

// The shown lines against the printed ones; a "…" line takes any number of lines.
bool lines_match(const std::vector<std::string>& shown, std::size_t i, const std::vector<std::string>& got,
                 std::size_t j) {
    if (i == shown.size()) return j == got.size();
    if (shown[i] == kEllipsis) {
        for (std::size_t k = j; k <= got.size(); ++k)
            if (lines_match(shown, i + 1, got, k)) return true;
        return false;
    }
    return j < got.size() && line_matches(shown[i], got[j]) && lines_match(shown, i + 1, got, j + 1);
}

// A line diff (longest common subsequence): "  " both, "- " shown only, "+ " printed only.
std::string diff(const std::vector<std::string>& shown, const std::vector<std::string>& got) {
    const std::size_t n = shown.size(), m = got.size();
    std::vector<std::vector<std::size_t>> lcs(n + 1, std::vector<std::size_t>(m + 1, 0));
    auto same = [&](std::size_t a, std::size_t b) { return shown[a] == kEllipsis || line_matches(shown[a], got[b]); };
    for (std::size_t a = n; a-- > 0;)
        for (std::size_t b = m; b-- > 0;)
            lcs[a][b] = same(a, b) ? lcs[a + 1][b + 1] + 1 : std::max(lcs[a + 1][b], lcs[a][b + 1]);
    std::string out;
    std::size_t a = 0, b = 0;
    while (a < n || b < m) {
        if (a < n && b < m && same(a, b)) {
            out += "  " + got[b] + "\n";
            ++a, ++b;
        } else if (b < m && (a == n || lcs[a][b + 1] >= lcs[a + 1][b])) {
            out += "+ " + got[b++] + "\n";
        } else {
            out += "- " + shown[a++] + "\n";
        }
    }
    return out;
}

std::string joined(const std::vector<std::string>& lines) {
    std::string s;
    for (const std::string& l : lines) s += l + "\n";
    return s;
}

std::string quoted_for_sh(const std::string& s) {
    std::string q = "'";
    for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return q + "'";
}

// Runs every example block of `doc` (a path under the source tree) and fails each
// command whose output or exit status is not what the document shows.
void check_document(const std::string& doc) {
    const fs::path source = samples_dir().parent_path();
    std::ifstream in(source / doc);
    ASSERT_TRUE(in) << "cannot read " << (source / doc);
    std::stringstream text;
    text << in.rdbuf();
    const std::vector<Block> blocks = example_blocks(split_lines(text.str()));
    ASSERT_FALSE(blocks.empty()) << doc << " has no example blocks";

    const std::string bin = fs::path(VOLIO_CLI).parent_path().string();
    const char* path = std::getenv("PATH");
    const std::vector<std::string> env{"PATH=" + bin + ":" + (path ? path : "/usr/bin:/bin"), "LC_ALL=C.UTF-8"};
    const fs::path corpus = corpus_dir();
    std::size_t skipped = 0, run = 0;
    for (const Block& b : blocks) {
        if (b.needs_corpus && corpus.empty()) {
            ++skipped;
            continue;
        }
        TempDir tmp;
        const fs::path work = tmp / "work";
        fs::create_directories(work);
        for (const auto& e : fs::directory_iterator(samples_dir()))
            if (e.is_regular_file()) fs::copy_file(e.path(), work / e.path().filename());
        if (!corpus.empty()) {
            fs::create_directories(tmp / "shared");
            fs::create_directory_symlink(corpus, tmp / "shared" / "corpus");
        }
        int last_exit = 0;
        bool last_checked = true;
        std::string last_command;
        std::size_t last_line = 0;
        for (const Step& s : b.steps) {
            const std::string where = doc + ":" + std::to_string(s.line);
            std::vector<std::string> got;
            if (s.command == "echo $?") {
                got = {std::to_string(last_exit)};
                last_checked = true;
            } else {
                EXPECT_TRUE(last_checked) << doc << ":" << last_line << ": `" << last_command << "` exited "
                                          << last_exit << "; show it with `$ echo $?`";
                const CommandResult r =
                    run_program("/bin/sh", {"-c", "cd " + quoted_for_sh(work.string()) + " && exec 2>&1 && " + s.command},
                                env);
                got = split_lines(r.out);
                last_exit = r.exit_code;
                last_checked = r.exit_code == 0;
                last_command = s.command;
                last_line = s.line;
                ++run;
            }
            EXPECT_TRUE(lines_match(s.shown, 0, got, 0))
                << where << ": `" << s.command << "` printed what the document does not show\n"
                << "--- shown in " << doc << " (-), printed (+):\n"
                << diff(s.shown, got) << "--- printed, to paste:\n"
                << joined(got);
        }
        EXPECT_TRUE(last_checked) << doc << ":" << last_line << ": `" << last_command << "` exited " << last_exit
                                  << "; show it with `$ echo $?`";
    }
    std::cout << doc << ": " << run << " commands run";
    if (skipped) std::cout << ", " << skipped << " example blocks skipped (they need ../shared/corpus, not found)";
    std::cout << "\n";
}

// The matcher itself: what "…" may and may not stand for.
TEST(DocExamples, EllipsisMatches) {
    EXPECT_TRUE(line_matches("median: … ms", "median: 4.12 ms"));
    EXPECT_TRUE(line_matches("a…", "a"));
    EXPECT_FALSE(line_matches("median: … ms", "median: 4.12 s"));
    EXPECT_FALSE(line_matches("exact", "exact "));
    const std::vector<std::string> got{"one", "two", "three"};
    EXPECT_TRUE(lines_match({"one", kEllipsis}, 0, got, 0));
    EXPECT_TRUE(lines_match({kEllipsis, "three"}, 0, got, 0));
    EXPECT_TRUE(lines_match({"one", kEllipsis, "two", "three"}, 0, got, 0));  // "…" may be no line
    EXPECT_FALSE(lines_match({"one", "three"}, 0, got, 0));
    EXPECT_FALSE(lines_match({"one", "two"}, 0, got, 0));
    EXPECT_EQ(diff({"one", "2", "three"}, got), "  one\n+ two\n- 2\n  three\n");
}

TEST(DocExamples, Readme) { check_document("README.md"); }
TEST(DocExamples, Usage) { check_document("converters/USAGE.md"); }

}  // namespace
}  // namespace volio::test
