#include "gaitkit/lipm/chain.h"

#include "gaitkit/lipm/transition.h"

namespace gaitkit::lipm {

// (14): X_{j+1} = A_j X_j + B1_j p_j + B2_j p_{j+1}. Walking backwards with
// S = A_m ... A_{j+1} (the product of the later transitions), segment j contributes
// S B2_j to boundary j+1 and S B1_j to boundary j; then S <- S A_j.
Chain chain(const std::vector<SegmentTiming>& segments) {
  Chain c;
  chain_into(segments, c);
  return c;
}

void chain_into(const std::vector<SegmentTiming>& segments, Chain& c, ChainCache* cache) {
  const int m = int(segments.size());
  c.B_hat.setZero(2, 2 * (m + 1));
  ChainCache local;  // without a cache: one that starts empty
  ChainCache& cc = cache ? *cache : local;
  cc.timing.resize(std::size_t(m), SegmentTiming{-1, -1});  // (never equal to a real segment)
  cc.transition.resize(std::size_t(m));
  Eigen::Matrix2d S = Eigen::Matrix2d::Identity();
  for (int j = m - 1; j >= 0; --j) {
    const SegmentTiming& sj = segments[std::size_t(j)];
    SegmentTiming& cached = cc.timing[std::size_t(j)];
    if (cached.omega != sj.omega || cached.duration != sj.duration) {
      cc.transition[std::size_t(j)] = transition(sj.omega, sj.duration);  // ERRATA E5
      cached = sj;
    }
    const Transition& t = cc.transition[std::size_t(j)];
    c.B_hat.block<2, 2>(0, 2 * (j + 1)) += S * t.B2;
    c.B_hat.block<2, 2>(0, 2 * j) += S * t.B1;
    S = S * t.A;
  }
  c.A_hat = S;
}

}  // namespace gaitkit::lipm
