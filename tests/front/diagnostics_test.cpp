// Diagnostics: the one table, message formatting, the rendered form, the
// duplicate filter, the cap and the call-chain notes.
#include "front/diagnostics.hpp"

#include <gtest/gtest.h>

#include <set>

using namespace shapes::front;

namespace {

TEST(Diagnostics, CodesAreUniqueSortedAndWellFormed) {
    std::set<std::string> seen;
    std::string previous;
    for (int i = 0; i < code_count(); ++i) {
        const CodeInfo& info = code_info(static_cast<Code>(i));
        std::string code = info.code;
        ASSERT_EQ(code.size(), 5u) << code;
        EXPECT_EQ(code.substr(0, 2), "E0") << code;
        EXPECT_TRUE(code[2] >= '1' && code[2] <= '5') << code;
        EXPECT_TRUE(seen.insert(code).second) << code;
        EXPECT_LT(previous, code);
        previous = code;
        EXPECT_GT(std::string(info.format).size(), 5u) << code;
    }
}

TEST(Diagnostics, FormatMessage) {
    EXPECT_EQ(format_message("a {} b {}", {"1", "2"}), "a 1 b 2");
    EXPECT_EQ(format_message("{} and {}", {"x"}), "x and ");
    EXPECT_EQ(format_message("no args", {}), "no args");
}

TEST(Diagnostics, RendersHeaderSourceLineAndCaret) {
    Diagnostics d;
    int f = d.add_file("wheel.shape", "const a = 1;\nlet x = raduis + 1;\n");
    d.error(Code::E0301, Loc{f, 2, 9, 6}, {"raduis", " (did you mean 'radius'?)"});
    EXPECT_EQ(d.render(), "wheel.shape:2:9: error[E0301]: unknown name 'raduis' (did you mean "
                          "'radius'?)\n"
                          " 2 | let x = raduis + 1;\n"
                          "   |         ^~~~~~\n");
    EXPECT_EQ(d.codes(), std::vector<std::string>{"E0301"});
    EXPECT_TRUE(d.has_errors());
}

TEST(Diagnostics, CaretFollowsTabsAndStaysOnTheLine) {
    Diagnostics d;
    int f = d.add_file("t.shape", "\t\tx = 1\r\n");
    d.error(Code::E0203, Loc{f, 1, 3, 50}, {"'x'"});
    std::string r = d.render();
    EXPECT_NE(r.find(" 1 | \t\tx = 1\n"), std::string::npos) << r;
    EXPECT_NE(r.find("   | \t\t^~~~~\n"), std::string::npos) << r; // clamped to the line
}

TEST(Diagnostics, ErrorWithoutAPosition) {
    Diagnostics d;
    d.error_in(Code::E0310, "missing.shape", {"missing.shape", "No such file or directory"});
    EXPECT_EQ(d.render(), "missing.shape: error[E0310]: cannot read 'missing.shape': No such file "
                          "or directory\n");
}

TEST(Diagnostics, DuplicatesAreDropped) {
    Diagnostics d;
    int f = d.add_file("t.shape", "abc\n");
    for (int i = 0; i < 3; ++i) d.error(Code::E0301, Loc{f, 1, 1, 3}, {"abc", ""});
    d.error(Code::E0301, Loc{f, 1, 2, 1}, {"bc", ""});
    EXPECT_EQ(d.error_count(), 2u);
}

TEST(Diagnostics, TheCapKeepsCounting) {
    Diagnostics d(3);
    int f = d.add_file("t.shape", "abcdef\n");
    for (int i = 1; i <= 5; ++i) d.error(Code::E0105, Loc{f, 1, i, 1}, {"'?'"});
    EXPECT_EQ(d.errors().size(), 3u);
    EXPECT_EQ(d.error_count(), 5u);
    std::string r = d.render();
    EXPECT_NE(r.find("note: 2 more errors not shown\n"), std::string::npos) << r;
}

TEST(Diagnostics, CallChainNotes) {
    Diagnostics d;
    int f = d.add_file("t.shape", "line one\nline two\n");
    d.call_stack().push_back({"outer", Loc{f, 1, 1, 4}});
    d.call_stack().push_back({"a lambda", Loc{f, 2, 6, 3}});
    d.error(Code::E0409, Loc{f, 2, 1, 4});
    d.call_stack().clear();
    EXPECT_EQ(d.render(), "t.shape:2:1: error[E0409]: division by zero\n"
                          " 2 | line two\n"
                          "   | ^~~~\n"
                          "note: in a lambda, called at t.shape:2:6\n"
                          "note: in 'outer', called at t.shape:1:1\n");
}

TEST(Diagnostics, DidYouMean) {
    std::vector<std::string> names = {"radius", "height", "rotate", "r"};
    EXPECT_EQ(did_you_mean("raduis", names), " (did you mean 'radius'?)");
    EXPECT_EQ(did_you_mean("hieght", names), " (did you mean 'height'?)");
    EXPECT_EQ(did_you_mean("wobble", names), "");
    EXPECT_EQ(did_you_mean("x", names), ""); // one letter: nothing is close enough
    EXPECT_EQ(did_you_mean("radius", names), "");
    EXPECT_EQ(edit_distance("kitten", "sitting"), 3u);
    EXPECT_EQ(edit_distance("qaud", "quad"), 1u);
    EXPECT_EQ(edit_distance("", "abc"), 3u);
}

} // namespace
