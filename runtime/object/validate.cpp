// The invariants of a decoded object: what the reader checks after decoding
// and the writer checks before encoding, so that no file either produces
// breaks them. The Newton evaluator relies on them without checking again:
//  - identity: module name 1..255 printable ASCII bytes;
//  - frame: scale finite and > 0, origin finite;
//  - every curve names a CSG pair below the identity's pair count and a
//    non-empty range of parameterization regions inside `regions`; the curves'
//    ranges partition `regions` (no region shared, none orphaned);
//  - every parameterization region has var <= 3, finite lo <= hi and a
//    non-empty range inside `conv`; the regions' ranges partition `conv`;
//  - a region's convergence regions tile [lo, hi] exactly: the first starts
//    at lo, each ends where the next starts, the last ends at hi (so they are
//    sorted), and each has finite lo <= hi and a finite start point;
//  - spline data is finite;
//  - object name: 0..255 printable ASCII bytes;
//  - curve links: prev and next are no_curve or index a curve other than the
//    piece itself; they agree (a.next == b exactly when b.prev == a), so the
//    pieces form disjoint chains and cycles; a closed piece is a whole curve
//    and has no links.
// Range checks are done in 64 bits, so first + count cannot wrap.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>

#include "format.hpp"

namespace shapes::shobj::format {

namespace {

std::string num(double v) {
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.17g", v);
    return buf;
}

// Checks that the ranges [first(i), first(i) + count(i)) of n owners
// partition [0, size); the ranges were checked to lie inside it. On failure
// returns {owner, item}: the owner whose range overlaps the ranges before it
// (in order of first) and the item where those end, or {n, item} with the
// first item that no owner holds.
template <class First, class Count>
std::optional<std::pair<uint64_t, uint64_t>> partition_flaw(uint64_t n, uint64_t size, First first,
                                                            Count count) {
    std::vector<uint64_t> order(n);
    std::iota(order.begin(), order.end(), uint64_t(0));
    std::stable_sort(order.begin(), order.end(),
                     [&](uint64_t a, uint64_t b) { return first(a) < first(b); });
    uint64_t next = 0;
    for (uint64_t i : order) {
        if (first(i) > next) return std::pair{n, next};
        if (first(i) < next) return std::pair{i, next};
        next += count(i);
    }
    if (next != size) return std::pair{n, next};
    return std::nullopt;
}

} // namespace

std::optional<Flaw> find_flaw(const Object& object) {
    const Identity& id = object.identity;
    const curve::CurveSet& cs = object.curves;
    auto flaw = [](SectionKind kind, uint64_t index, uint64_t field, std::string message) {
        return std::optional<Flaw>(Flaw{kind, index, field, std::move(message)});
    };

    if (id.module.empty() || id.module.size() > module_max)
        return flaw(SectionKind::identity, 0, identity_fixed,
                    "module name is " + std::to_string(id.module.size()) +
                        " bytes long, must be 1 to " + std::to_string(module_max));
    for (size_t i = 0; i < id.module.size(); ++i) {
        unsigned char c = static_cast<unsigned char>(id.module[i]);
        if (c < 0x21 || c > 0x7e)
            return flaw(SectionKind::identity, 0, identity_fixed + i,
                        "module name byte " + std::to_string(i) + " is " + std::to_string(c) +
                            ", not printable ASCII");
    }

    if (object.object_name.size() > object_name_max)
        return flaw(SectionKind::object_name, 0, 0,
                    "object name is " + std::to_string(object.object_name.size()) +
                        " bytes long, at most " + std::to_string(object_name_max));
    for (size_t i = 0; i < object.object_name.size(); ++i) {
        unsigned char c = static_cast<unsigned char>(object.object_name[i]);
        if (c < 0x21 || c > 0x7e)
            return flaw(SectionKind::object_name, 0, i,
                        "object name byte " + std::to_string(i) + " is " + std::to_string(c) +
                            ", not printable ASCII");
    }

    if (!std::isfinite(cs.scale) || !(cs.scale > 0))
        return flaw(SectionKind::frame, 0, 0,
                    "scale is " + num(cs.scale) + ", must be finite and positive");
    for (int k = 0; k < 3; ++k)
        if (!std::isfinite(cs.origin[k]))
            return flaw(SectionKind::frame, 0, 8 + 8 * k,
                        "origin[" + std::to_string(k) + "] is " + num(cs.origin[k]));

    const uint64_t n_regions = cs.regions.size(), n_conv = cs.conv.size();
    for (uint64_t i = 0; i < cs.curves.size(); ++i) {
        const curve::Curve& c = cs.curves[i];
        auto at = [&](uint64_t field, std::string m) {
            return flaw(SectionKind::curves, i, field, "curve " + std::to_string(i) + ": " + m);
        };
        if (c.pair >= id.pair_count)
            return at(curve_pair, "CSG pair " + std::to_string(c.pair) + " is not below the " +
                                      std::to_string(id.pair_count) + " pairs of the code");
        if (c.region_count == 0) return at(curve_count, "has no parameterization regions");
        if (uint64_t(c.first_region) + c.region_count > n_regions)
            return at(curve_first, "parameterization regions " + std::to_string(c.first_region) +
                                       " + " + std::to_string(c.region_count) + " run past the " +
                                       std::to_string(n_regions) + " there are");
    }

    // Curve links: every link in range first, then their agreement, so that
    // a link to a curve that does not exist is named as such.
    const uint64_t n_curves = cs.curves.size();
    auto link_flaw = [&](uint64_t i, uint64_t field, std::string m) {
        return flaw(SectionKind::curve_links, i, field, "curve " + std::to_string(i) + ": " + m);
    };
    for (int pass = 0; pass < 2; ++pass)
        for (uint64_t i = 0; i < n_curves; ++i) {
            const curve::Curve& c = cs.curves[i];
            for (uint64_t field : {link_prev, link_next}) {
                const bool is_prev = field == link_prev;
                const uint32_t link = is_prev ? c.prev : c.next;
                const std::string name = is_prev ? "prev" : "next";
                if (link == curve::no_curve) continue;
                if (pass == 0) {
                    if (c.closed)
                        return link_flaw(i, field,
                                         "is closed (a whole curve), but its " + name +
                                             " links to curve " + std::to_string(link));
                    if (link >= n_curves)
                        return link_flaw(i, field,
                                         name + " is curve " + std::to_string(link) +
                                             ", but there are " + std::to_string(n_curves) +
                                             " curves");
                    if (link == i) return link_flaw(i, field, name + " links the curve to itself");
                    continue;
                }
                const curve::Curve& o = cs.curves[link];
                const uint32_t back = is_prev ? o.next : o.prev;
                if (back != i)
                    return link_flaw(i, field,
                                     name + " is curve " + std::to_string(link) + ", whose " +
                                         (is_prev ? "next" : "prev") + " is " +
                                         (back == curve::no_curve
                                              ? std::string("none")
                                              : "curve " + std::to_string(back)) +
                                         ", not curve " + std::to_string(i));
            }
        }

    for (uint64_t j = 0; j < n_regions; ++j) {
        const curve::ParamRegion& r = cs.regions[j];
        auto at = [&](uint64_t field, std::string m) {
            return flaw(SectionKind::param_regions, j, field,
                        "parameterization region " + std::to_string(j) + ": " + m);
        };
        if (r.var > 3) return at(region_var, "variable u" + std::to_string(r.var) + " is not 0..3");
        if (!std::isfinite(r.lo)) return at(region_lo, "lo is " + num(r.lo));
        if (!std::isfinite(r.hi)) return at(region_hi, "hi is " + num(r.hi));
        if (!(r.lo <= r.hi)) return at(region_lo, "lo " + num(r.lo) + " > hi " + num(r.hi));
        if (r.conv_count == 0) return at(region_count, "has no convergence regions");
        if (uint64_t(r.first_conv) + r.conv_count > n_conv)
            return at(region_first, "convergence regions " + std::to_string(r.first_conv) + " + " +
                                        std::to_string(r.conv_count) + " run past the " +
                                        std::to_string(n_conv) + " there are");
    }

    for (uint64_t k = 0; k < n_conv; ++k) {
        const curve::ConvergenceRegion& v = cs.conv[k];
        auto at = [&](uint64_t field, std::string m) {
            return flaw(SectionKind::conv_regions, k, field,
                        "convergence region " + std::to_string(k) + ": " + m);
        };
        if (!std::isfinite(v.lo)) return at(conv_lo, "lo is " + num(v.lo));
        if (!std::isfinite(v.hi)) return at(conv_hi, "hi is " + num(v.hi));
        if (!(v.lo <= v.hi)) return at(conv_lo, "lo " + num(v.lo) + " > hi " + num(v.hi));
        for (int s = 0; s < 3; ++s)
            if (!std::isfinite(v.start[s]))
                return at(conv_start + 8 * s,
                          "start[" + std::to_string(s) + "] is " + num(v.start[s]));
    }

    for (uint64_t j = 0; j < object.spline.size(); ++j)
        if (!std::isfinite(object.spline[j]))
            return flaw(SectionKind::spline, j, 0,
                        "spline value " + std::to_string(j) + " is " + num(object.spline[j]));

    if (auto p = partition_flaw(
            cs.curves.size(), n_regions, [&](uint64_t i) { return cs.curves[i].first_region; },
            [&](uint64_t i) { return cs.curves[i].region_count; })) {
        auto [owner, item] = *p;
        if (owner == cs.curves.size())
            return flaw(SectionKind::param_regions, item, 0,
                        "parameterization region " + std::to_string(item) + " belongs to no curve");
        return flaw(SectionKind::curves, owner, curve_first,
                    "curve " + std::to_string(owner) + ": its regions start at " +
                        std::to_string(cs.curves[owner].first_region) +
                        ", but the curves before it end at " + std::to_string(item) +
                        " (regions shared)");
    }
    if (auto p = partition_flaw(
            n_regions, n_conv, [&](uint64_t j) { return cs.regions[j].first_conv; },
            [&](uint64_t j) { return cs.regions[j].conv_count; })) {
        auto [owner, item] = *p;
        if (owner == n_regions)
            return flaw(SectionKind::conv_regions, item, 0,
                        "convergence region " + std::to_string(item) +
                            " belongs to no parameterization region");
        return flaw(SectionKind::param_regions, owner, region_first,
                    "parameterization region " + std::to_string(owner) +
                        ": its convergence regions start at " +
                        std::to_string(cs.regions[owner].first_conv) +
                        ", but the regions before it end at " + std::to_string(item) +
                        " (convergence regions shared)");
    }

    for (uint64_t j = 0; j < n_regions; ++j) {
        const curve::ParamRegion& r = cs.regions[j];
        double expect = r.lo;
        for (uint64_t k = r.first_conv; k < uint64_t(r.first_conv) + r.conv_count; ++k) {
            if (cs.conv[k].lo != expect)
                return flaw(SectionKind::conv_regions, k, conv_lo,
                            "convergence region " + std::to_string(k) + " starts at " +
                                num(cs.conv[k].lo) + ", but must start at " + num(expect) +
                                " to tile parameterization region " + std::to_string(j) + " [" +
                                num(r.lo) + ", " + num(r.hi) + "]");
            expect = cs.conv[k].hi;
        }
        if (expect != r.hi) {
            uint64_t last = uint64_t(r.first_conv) + r.conv_count - 1;
            return flaw(SectionKind::conv_regions, last, conv_hi,
                        "convergence region " + std::to_string(last) + " ends at " + num(expect) +
                            ", but parameterization region " + std::to_string(j) + " ends at " +
                            num(r.hi));
        }
    }
    return std::nullopt;
}

uint64_t flaw_offset(const Flaw& flaw, const std::vector<SectionInfo>& sections) {
    const KindInfo* k = find_kind(uint32_t(flaw.kind));
    for (const SectionInfo& s : sections)
        if (s.kind == uint32_t(flaw.kind)) return s.offset + flaw.index * k->record + flaw.field;
    return 0;
}

} // namespace shapes::shobj::format

namespace shapes::shobj {

std::optional<Error> validate(const Object& object) {
    std::optional<format::Flaw> flaw = format::find_flaw(object);
    if (!flaw) return std::nullopt;
    return Error{format::flaw_offset(*flaw, layout(object)), flaw->message};
}

} // namespace shapes::shobj
