#include <chrono>
#include <deque>
#include <random>

#include "nde5d/core/error.hpp"
#include "nde5d/order/kd_tree.hpp"
#include "nde5d/order/tour.hpp"

namespace nde5d::order {

namespace {

// A closed tour in an array with each city's position, plus an orientation
// flag: reversing a path flips whichever side is shorter, and flipping the
// long side is the short side's reversal read backwards. So every reversal
// costs at most n/2 swaps, and "next" and "prev" follow the flag.
class ArrayTour {
 public:
  explicit ArrayTour(const std::vector<int>& order)
      : n_(static_cast<int>(order.size())), city_(order), pos_(order.size()) {
    for (int i = 0; i < n_; ++i) pos_[static_cast<size_t>(city_[static_cast<size_t>(i)])] = i;
  }

  [[nodiscard]] int next(int c) const { return step(c, reversed_ ? -1 : 1); }
  [[nodiscard]] int prev(int c) const { return step(c, reversed_ ? 1 : -1); }

  /// Is b on the forward path from a to c (inclusive)?
  [[nodiscard]] bool between(int a, int b, int c) const {
    const int la = logical(a), lb = logical(b), lc = logical(c);
    return la <= lc ? (la <= lb && lb <= lc) : (lb >= la || lb <= lc);
  }

  /// Reverses the forward path a..b: ... p a x .. y b q ... becomes ... p b y .. x a q ...
  void reverse_path(int a, int b) {
    int i = pos_[static_cast<size_t>(reversed_ ? b : a)];
    int j = pos_[static_cast<size_t>(reversed_ ? a : b)];
    const int len = (j - i + n_) % n_ + 1;
    if (2 * len > n_) {  // reverse the complement instead, and read the tour the other way
      const int ni = (j + 1) % n_, nj = (i - 1 + n_) % n_;
      i = ni;
      j = nj;
      reversed_ = !reversed_;
      if (len == n_) return;
    }
    for (int k = (j - i + n_) % n_ + 1; k > 1; k -= 2) {
      std::swap(city_[static_cast<size_t>(i)], city_[static_cast<size_t>(j)]);
      pos_[static_cast<size_t>(city_[static_cast<size_t>(i)])] = i;
      pos_[static_cast<size_t>(city_[static_cast<size_t>(j)])] = j;
      i = (i + 1) % n_;
      j = (j - 1 + n_) % n_;
    }
  }

  /// The cities in forward order, starting at `first`.
  [[nodiscard]] std::vector<int> order_from(int first) const {
    std::vector<int> out;
    out.reserve(static_cast<size_t>(n_));
    int c = first;
    for (int k = 0; k < n_; ++k, c = next(c)) out.push_back(c);
    return out;
  }

 private:
  [[nodiscard]] int step(int c, int d) const {
    return city_[static_cast<size_t>((pos_[static_cast<size_t>(c)] + d + n_) % n_)];
  }
  [[nodiscard]] int logical(int c) const {
    return reversed_ ? n_ - 1 - pos_[static_cast<size_t>(c)] : pos_[static_cast<size_t>(c)];
  }
  int n_;
  std::vector<int> city_;
  std::vector<int> pos_;
  bool reversed_ = false;
};

class LocalSearch {
 public:
  LocalSearch(const Cost& cost, const std::vector<int>& tour, std::vector<std::vector<int>> cand)
      : d_(cost),
        n_(cost.size()),
        tour_(tour),
        cand_(std::move(cand)),
        active_(static_cast<size_t>(n_), 0) {}

  // Runs moves until no city's don't-look bit is off, or `out_of_time`
  // says stop (checked every 256 cities); returns the change in length.
  template <typename Deadline>
  double optimise(const Deadline& out_of_time) {
    double change = 0.0;
    for (long visits = 0; !queue_.empty(); ++visits) {
      if (visits % 256 == 255 && out_of_time()) break;
      const int a = queue_.front();
      queue_.pop_front();
      active_[static_cast<size_t>(a)] = 0;
      double delta = 0.0;
      if (two_opt(a, delta) || or_opt(a, delta)) {
        change += delta;
        ++moves_;
      }
    }
    return change;
  }

  void activate(int c) {
    if (active_[static_cast<size_t>(c)]) return;
    active_[static_cast<size_t>(c)] = 1;
    queue_.push_back(c);
  }

  // A segment-local double bridge: ... p S1 S2 q ... becomes ... p S2 S1 q ...
  double kick(std::mt19937& rng) {
    const int max_len = std::max(1, std::min(50, n_ / 4));
    std::uniform_int_distribution<int> city(0, n_ - 1), len(1, max_len);
    const int s1f = city(rng);
    int s1l = s1f;
    for (int k = len(rng); k > 1; --k) s1l = tour_.next(s1l);
    const int s2f = tour_.next(s1l);
    int s2l = s2f;
    for (int k = len(rng); k > 1; --k) s2l = tour_.next(s2l);
    const int p = tour_.prev(s1f), q = tour_.next(s2l);
    if (p == s2l || q == s1f || p == q) return 0.0;  // the two segments wrap the whole tour
    const double delta =
        d_(p, s2f) + d_(s2l, s1f) + d_(s1l, q) - d_(p, s1f) - d_(s1l, s2f) - d_(s2l, q);
    reverse(s1f, s2l);
    reverse(s2l, s2f);
    reverse(s1l, s1f);
    for (int c : {p, q, s1f, s1l, s2f, s2l}) activate(c);
    return delta;
  }

  void start_journal() {
    journal_.clear();
    journaling_ = true;
  }
  void undo_journal() {
    journaling_ = false;
    for (auto it = journal_.rbegin(); it != journal_.rend(); ++it)
      tour_.reverse_path(it->second, it->first);
    journal_.clear();
  }
  void commit_journal() {
    journaling_ = false;
    journal_.clear();
  }
  void clear_queue() {
    for (int c : queue_) active_[static_cast<size_t>(c)] = 0;
    queue_.clear();
  }

  [[nodiscard]] const ArrayTour& tour() const { return tour_; }
  [[nodiscard]] long moves() const { return moves_; }

 private:
  static constexpr double kEps = 1e-10;

  void reverse(int a, int b) {
    tour_.reverse_path(a, b);
    if (journaling_) journal_.emplace_back(a, b);
  }

  // Replaces edges (a, next a) and (c, next c) by (a, c) and (next a, next c), or
  // the same with prev.
  bool two_opt(int a, double& delta) {
    for (int forward = 1; forward >= 0; --forward) {
      const int b = forward ? tour_.next(a) : tour_.prev(a);
      const double d_ab = d_(a, b);
      for (int c : cand_[static_cast<size_t>(a)]) {
        const double d_ac = d_(a, c);
        if (d_ac >= d_ab - kEps) break;  // candidates are nearest first
        const int e = forward ? tour_.next(c) : tour_.prev(c);
        if (c == b || e == a) continue;
        const double change = d_ac + d_(b, e) - d_ab - d_(c, e);
        if (change >= -kEps) continue;
        if (forward)
          reverse(b, c);
        else
          reverse(c, b);
        for (int x : {a, b, c, e}) activate(x);
        delta = change;
        return true;
      }
    }
    return false;
  }

  // Moves the segment of 1 to 3 stops starting (or ending) at a between two
  // neighbours of one of its ends, in either orientation.
  bool or_opt(int a, double& delta) {
    if (n_ < 8) return false;
    for (int len = 1; len <= 3; ++len) {
      for (int forward = 1; forward >= 0; --forward) {
        int s1 = a, s2 = a;
        for (int k = 1; k < len; ++k) forward ? s2 = tour_.next(s2) : s1 = tour_.prev(s1);
        const int p = tour_.prev(s1), q = tour_.next(s2);
        const double removed = d_(p, s1) + d_(s2, q) - d_(p, q);
        if (removed <= kEps) continue;
        for (int end : {s1, s2}) {
          for (int c : cand_[static_cast<size_t>(end)]) {
            if (d_(end, c) >= removed - kEps) break;
            if (tour_.between(s1, c, s2)) continue;
            for (int side = 0; side < 2; ++side) {
              const int e1 = side == 0 ? c : tour_.prev(c);
              const int e2 = side == 0 ? tour_.next(c) : c;
              if (tour_.between(s1, e1, s2) || tour_.between(s1, e2, s2)) continue;
              const double base = d_(e1, e2);
              const double keep = d_(e1, s1) + d_(s2, e2) - base;  // e1 s1..s2 e2
              const double flip = d_(e1, s2) + d_(s1, e2) - base;  // e1 s2..s1 e2
              const double change = std::min(keep, flip) - removed;
              if (change >= -kEps) continue;
              // p [s1..s2] q .. e1 e2  ->  p q .. e1 [s2..s1] e2  (-> [s1..s2] if kept)
              reverse(s1, e1);
              reverse(e1, q);
              if (keep <= flip) reverse(s2, s1);
              for (int x : {p, q, s1, s2, e1, e2}) activate(x);
              delta = change;
              return true;
            }
          }
        }
      }
    }
    return false;
  }

  const Cost& d_;
  int n_;
  ArrayTour tour_;
  std::vector<std::vector<int>> cand_;
  std::vector<unsigned char> active_;
  std::deque<int> queue_;
  std::vector<std::pair<int, int>> journal_;
  bool journaling_ = false;
  long moves_ = 0;
};

}  // namespace

LocalSearchStats improve_tour(const Cost& cost, std::vector<int>& tour,
                              const LocalSearchOptions& options,
                              std::vector<std::vector<int>> candidates) {
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  const int n = cost.size();
  if (!is_permutation_of(tour, n))
    throw InputError("local search: the start tour is not a permutation of the " +
                     std::to_string(n) + " stops");
  LocalSearchStats stats;
  stats.start_length = tour_length(cost, tour);
  stats.length = stats.start_length;
  if (n < 5) return stats;
  if (candidates.empty()) candidates = neighbour_lists(cost.points(), options.neighbours);
  if (static_cast<int>(candidates.size()) != n)
    throw InputError("local search: " + std::to_string(candidates.size()) +
                     " candidate lists for " + std::to_string(n) + " stops");

  const auto out_of_time = [&] {
    return options.time_limit_s > 0 &&
           std::chrono::duration<double>(Clock::now() - t0).count() > options.time_limit_s;
  };
  LocalSearch search(cost, tour, std::move(candidates));
  for (int c : tour) search.activate(c);
  search.optimise(out_of_time);  // on a million stops the budget may end here

  std::mt19937 rng(options.seed);
  const bool has_budget = options.max_kicks >= 0 || options.time_limit_s > 0;
  for (long k = 0; has_budget && (options.max_kicks < 0 || k < options.max_kicks); ++k) {
    if (k % 64 == 0 && out_of_time()) break;
    search.start_journal();
    const double change = search.kick(rng) + search.optimise(out_of_time);
    if (change < -1e-9) {
      search.commit_journal();
    } else {
      search.clear_queue();
      search.undo_journal();
    }
    ++stats.kicks;
  }
  std::vector<int> improved = search.tour().order_from(tour.front());
  const double final_length = tour_length(cost, improved);
  if (final_length <= stats.start_length) {  // guard the promise against rounding drift
    tour = std::move(improved);
    stats.length = final_length;
  }
  stats.improving_moves = search.moves();
  stats.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  return stats;
}

}  // namespace nde5d::order
