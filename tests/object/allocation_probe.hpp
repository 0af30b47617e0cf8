// The largest single operator new request since the last reset
// (allocation_probe.cpp replaces the global operator new to record it).
#pragma once

#include <cstddef>

namespace shapes::shobj::test {
void reset_largest_allocation();
size_t largest_allocation();
} // namespace shapes::shobj::test
