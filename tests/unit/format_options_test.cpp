// Every format lists the option keys its writer and reader take (FormatInfo::
// write_options, read_options; `volio formats` prints them): each listed key and
// value is accepted, and a writer refuses, by name, every key it does not list.
#include <gtest/gtest.h>

#include <set>
#include <string>
#include <vector>

#include "volio/format.h"

namespace {

using namespace volio;

// The values of an option listed as "a|b|c"; empty for a form such as "ID".
std::vector<std::string> listed_values(std::string_view values) {
    for (char c : values)
        if (!(c == '|' || c == '-' || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9'))) return {};
    std::vector<std::string> out;
    std::size_t at = 0;
    while (at <= values.size()) {
        const auto bar = values.find('|', at);
        const auto end = bar == std::string_view::npos ? values.size() : bar;
        out.emplace_back(values.substr(at, end - at));
        at = end + 1;
    }
    return out;
}

// Every key any format lists, for writing or reading.
std::set<std::string> all_keys() {
    std::set<std::string> keys;
    for (const FormatInfo* f : formats()) {
        for (const OptionInfo& o : f->write_options) keys.emplace(o.key);
        for (const OptionInfo& o : f->read_options) keys.emplace(o.key);
    }
    return keys;
}

TEST(FormatOptions, EveryListedOptionIsDescribed) {
    for (const FormatInfo* f : formats()) {
        for (const auto* list : {&f->write_options, &f->read_options})
            for (const OptionInfo& o : *list) {
                EXPECT_FALSE(o.key.empty()) << f->name;
                EXPECT_FALSE(o.values.empty()) << f->name << " " << o.key;
                EXPECT_FALSE(o.description.empty()) << f->name << " " << o.key;
            }
        if (!f->make_writer) {
            EXPECT_TRUE(f->write_options.empty()) << f->name << " has no writer";
        }
        if (!f->make_reader) {
            EXPECT_TRUE(f->read_options.empty()) << f->name << " has no reader";
        }
    }
}

TEST(FormatOptions, WritersTakeEachListedValue) {
    std::size_t tried = 0;
    for (const FormatInfo* f : formats()) {
        if (!f->make_writer) continue;
        for (const OptionInfo& o : f->write_options) {
            const auto values = listed_values(o.values);
            ASSERT_FALSE(values.empty()) << f->name << ": writer option " << o.key << " lists no values";
            for (const std::string& v : values) {
                Status st = f->make_writer()->configure({{std::string(o.key), v}});
                EXPECT_TRUE(st) << f->name << " --option " << o.key << "=" << v << ": "
                                << (st ? "" : st.error().message);
                ++tried;
            }
        }
    }
    EXPECT_GE(tried, 12u);  // xvf, nrrd and tiff list theirs
}

// A key a writer does not list is refused, and the message names it: so a writer
// that took one more key than it lists would fail here for keys listed elsewhere.
TEST(FormatOptions, WritersRefuseEveryKeyTheyDoNotList) {
    std::set<std::string> keys = all_keys();
    keys.emplace("no-such-option");
    for (const FormatInfo* f : formats()) {
        if (!f->make_writer) continue;
        std::set<std::string> listed;
        for (const OptionInfo& o : f->write_options) listed.emplace(o.key);
        for (const std::string& k : keys) {
            if (listed.count(k)) continue;
            Status st = f->make_writer()->configure({{k, "1"}});
            ASSERT_FALSE(st) << f->name << " takes --option " << k << " without listing it";
            EXPECT_EQ(st.error().code, Errc::usage) << f->name << " " << k;
            EXPECT_NE(st.error().message.find(k), std::string::npos)
                << f->name << ": the refusal does not name '" << k << "': " << st.error().message;
        }
    }
}

TEST(FormatOptions, ReadersTakeEachListedValue) {
    std::size_t tried = 0;
    for (const FormatInfo* f : formats()) {
        if (!f->make_reader) continue;
        for (const OptionInfo& o : f->read_options) {
            auto values = listed_values(o.values);
            if (values.empty()) values = {o.key == "raw" ? "4x4x4:uint8" : "1"};  // a form: one value of it
            for (const std::string& v : values) {
                Status st = f->make_reader()->configure({{std::string(o.key), v}});
                EXPECT_TRUE(st) << f->name << " --read-option " << o.key << "=" << v << ": "
                                << (st ? "" : st.error().message);
                ++tried;
            }
        }
    }
    EXPECT_GE(tried, 18u);
}

// Readers check the values of the enumerated keys they take.
TEST(FormatOptions, ReadersRefuseAValueNotListed) {
    for (const auto& [format, key] : std::vector<std::pair<std::string, std::string>>{
             {"nrrd", "nrrd-endian"}, {"nrrd", "allow-external-data"}, {"pnm", "single-file"},
             {"imagestack", "single-file"}, {"raw", "raw"}}) {
        Status st = find_format(format)->make_reader()->configure({{key, "sideways"}});
        ASSERT_FALSE(st) << format << " " << key << "=sideways";
        EXPECT_EQ(st.error().code, Errc::usage);
    }
}

}  // namespace
