// The fibers over the lattice's parts (partition.hpp): Newton's work items (a group's lane
// batches of `lanes` fibers, the fibers that go through Newton in lockstep) dealt to the parts in
// their order, each part a contiguous run of items whose points balance. A part's items of one
// group are fibers [l0, l1) of it: a sub-group with the group's law, spacing and tethers, whose
// lane batches are the group's own (l0 is a batch's first lane), so Newton does the same
// arithmetic on it. One part owns every group whole.
#pragma once
#include <algorithm>
#include <vector>

#include "solver/scene/setup.hpp"

namespace ff {

struct fiber_share {
  struct piece {
    int group, l0, l1;  // fibers [l0, l1) of a group
  };
  std::vector<std::vector<piece>> of;  // each part's pieces, in group order

  fiber_share(const std::vector<group_init>& init, int lanes, int parts) : of(parts) {
    struct item {
      int group, l0, l1;
      long points;
    };
    std::vector<item> items;
    long total = 0;
    for (int g = 0; g < int(init.size()); ++g)
      for (int l = 0; l < init[g].nf; l += lanes) {
        const int e = std::min(l + lanes, init[g].nf);
        items.push_back({g, l, e, long(e - l) * init[g].np});
        total += items.back().points;
      }
    long before = 0;  // points of the items dealt so far
    int r = 0;
    for (const item& it : items) {
      while (r + 1 < parts && before * parts >= long(r + 1) * total) ++r;  // r's share is full
      std::vector<piece>& mine = of[r];
      if (!mine.empty() && mine.back().group == it.group && mine.back().l1 == it.l0)
        mine.back().l1 = it.l1;
      else
        mine.push_back({it.group, it.l0, it.l1});
      before += it.points;
    }
  }

  // Part r's sub-groups: fibers [l0, l1) of each of its groups (point k of fiber l at k nf + l).
  std::vector<group_init> owned(const std::vector<group_init>& init, int r) const {
    std::vector<group_init> out;
    for (const piece& p : of[r]) out.push_back(slice(init[p.group], p.l0, p.l1));
    return out;
  }
  static group_init slice(const group_init& gi, int l0, int l1) {
    group_init s = gi;
    s.nf = l1 - l0;
    const auto cut = [&](const auto& v, int per) {  // per values per point, k nf + l
      std::remove_const_t<std::remove_reference_t<decltype(v)>> o;
      if (v.empty()) return o;
      for (int k = 0; k < gi.np; ++k)
        for (int l = l0; l < l1; ++l)
          for (int c = 0; c < per; ++c) o.push_back(v[(size_t(k) * gi.nf + l) * per + c]);
      return o;
    };
    s.x = cut(gi.x, 1), s.y = cut(gi.y, 1), s.z = cut(gi.z, 1);
    s.kappa = cut(gi.kappa, 1), s.period = cut(gi.period, 1);
    s.amp = cut(gi.amp, 3), s.offset = cut(gi.offset, 3);
    if (!gi.ids.empty()) s.ids.assign(gi.ids.begin() + l0, gi.ids.begin() + l1);
    return s;
  }
};

}  // namespace ff
