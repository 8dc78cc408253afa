#include "tidewatch/eval/metrics.hpp"

#include <cmath>
#include <cstdio>
#include <map>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "tidewatch/tracking/assignment.hpp"

namespace tidewatch::eval {

namespace {

/// Identity keys: known ids are >= 0; unknown ones get unique negative keys.
struct IdentityKeys {
  long next_unknown = -1;
  long key(int id) { return id >= 0 ? id : next_unknown--; }
};

}  // namespace

MotMetrics mot_metrics(const std::vector<EvalFrame>& frames, const std::vector<FrameEvaluation>& evaluations,
                       double min_iou) {
  if (frames.size() != evaluations.size()) {
    throw std::invalid_argument("mot_metrics: " + std::to_string(frames.size()) + " frames but " +
                                std::to_string(evaluations.size()) + " evaluations");
  }
  MotMetrics m;
  IdentityKeys gt_keys, track_keys;
  std::map<long, long> last_track_of_gt;             // gt identity -> track identity at its last match
  std::map<std::pair<long, long>, long> overlap;     // (gt identity, track identity) -> frames with IoU >= min
  std::map<long, int> gt_index, track_index;         // identity -> row / column of the IDF1 matrix
  long gt_boxes = 0, reported_boxes = 0;
  double iou_sum = 0.0;

  for (std::size_t f = 0; f < frames.size(); ++f) {
    const EvalFrame& frame = frames[f];
    const FrameEvaluation& e = evaluations[f];
    if (e.gt_counted.size() != frame.ground_truth.size() || e.reported_counted.size() != frame.reported.size()) {
      throw std::invalid_argument("mot_metrics: evaluation " + std::to_string(f) + " does not belong to its frame");
    }
    std::vector<long> gk(frame.ground_truth.size()), tk(frame.reported.size());
    for (std::size_t g = 0; g < gk.size(); ++g) gk[g] = gt_keys.key(frame.ground_truth[g].id);
    for (std::size_t r = 0; r < tk.size(); ++r) tk[r] = track_keys.key(frame.reported[r].track_id);

    m.ground_truth += e.ground_truth_counted;
    m.tp += e.tp;
    m.fp += e.fp;
    m.fn += e.fn;
    for (std::size_t k = 0; k < e.match_gt.size(); ++k) {
      const long g = gk[static_cast<std::size_t>(e.match_gt[k])];
      const long t = tk[static_cast<std::size_t>(e.match_reported[k])];
      auto it = last_track_of_gt.find(g);
      if (it != last_track_of_gt.end() && it->second != t) ++m.id_switches;
      last_track_of_gt[g] = t;
      iou_sum += e.match_iou[k];
    }
    // IDF1 overlaps between counted ground truth and counted reports.
    for (std::size_t g = 0; g < gk.size(); ++g) {
      if (!e.gt_counted[g]) continue;
      ++gt_boxes;
      gt_index.emplace(gk[g], static_cast<int>(gt_index.size()));
      for (std::size_t r = 0; r < tk.size(); ++r) {
        if (!e.reported_counted[r]) continue;
        if (box_iou(frame.ground_truth[g].box_px, frame.reported[r].box_px) >= min_iou) ++overlap[{gk[g], tk[r]}];
      }
    }
    for (std::size_t r = 0; r < tk.size(); ++r) {
      if (!e.reported_counted[r]) continue;
      ++reported_boxes;
      track_index.emplace(tk[r], static_cast<int>(track_index.size()));
    }
  }
  if (m.ground_truth > 0) {
    m.mota = 1.0 - static_cast<double>(m.fn + m.fp + m.id_switches) / static_cast<double>(m.ground_truth);
  }
  if (m.tp > 0) m.motp_iou = iou_sum / static_cast<double>(m.tp);

  // Global optimal identity matching: every pair is allowed (cost 0 when they never overlap), so
  // the minimum of -overlap is the maximum total of shared frames.
  tracking::CostMatrix c(static_cast<int>(gt_index.size()), static_cast<int>(track_index.size()), 0.0);
  for (const auto& [pair, count] : overlap) {
    c(gt_index.at(pair.first), track_index.at(pair.second)) = -static_cast<double>(count);
  }
  const tracking::AssignmentResult a = tracking::HungarianSolver().solve(c);
  m.idtp = std::lround(-a.total_cost);
  m.idfn = gt_boxes - m.idtp;
  m.idfp = reported_boxes - m.idtp;
  const long denom = 2 * m.idtp + m.idfp + m.idfn;
  if (denom > 0) m.idf1 = 2.0 * static_cast<double>(m.idtp) / static_cast<double>(denom);
  return m;
}

namespace {

// The counted boxes of one frame: identity keys and their IoU matrix.
struct HotaFrame {
  std::vector<long> gt, tr;
  std::vector<double> iou;  // gt-major, gt.size() x tr.size()
};

// Every frame's counted boxes, and per identity and identity pair the sequence-level counts HOTA needs.
struct HotaSequence {
  std::vector<HotaFrame> frames;
  std::map<long, double> gt_count, tr_count;          // identity -> boxes
  std::map<std::pair<long, long>, double> potential;  // (gt, tr) -> summed per-frame soft IoU

  // Alignment of two identities: the soft IoU shared over their total presence.
  double alignment(long g, long t) const {
    const auto it = potential.find({g, t});
    if (it == potential.end()) return 0.0;
    return it->second / (gt_count.at(g) + tr_count.at(t) - it->second);
  }
};

// One frame's counted boxes, their IoU matrix and their share of the identity counts.
HotaFrame collect_hota_frame(const EvalFrame& frame, const FrameEvaluation& e, IdentityKeys& gt_keys,
                             IdentityKeys& track_keys, HotaSequence& seq) {
  HotaFrame d;
  std::vector<const cv::Rect2d*> gb, tb;
  for (std::size_t g = 0; g < frame.ground_truth.size(); ++g) {
    const long key = gt_keys.key(frame.ground_truth[g].id);  // unknown ids: one identity per box
    if (!e.gt_counted[g]) continue;
    d.gt.push_back(key);
    gb.push_back(&frame.ground_truth[g].box_px);
  }
  for (std::size_t r = 0; r < frame.reported.size(); ++r) {
    const long key = track_keys.key(frame.reported[r].track_id);
    if (!e.reported_counted[r]) continue;
    d.tr.push_back(key);
    tb.push_back(&frame.reported[r].box_px);
  }
  const std::size_t ng = d.gt.size(), nt = d.tr.size();
  d.iou.assign(ng * nt, 0.0);
  std::vector<double> row_sum(ng, 0.0), col_sum(nt, 0.0);
  for (std::size_t g = 0; g < ng; ++g) {
    for (std::size_t t = 0; t < nt; ++t) {
      const double v = box_iou(*gb[g], *tb[t]);
      d.iou[g * nt + t] = v;
      row_sum[g] += v;
      col_sum[t] += v;
    }
  }
  for (long k : d.gt) seq.gt_count[k] += 1.0;
  for (long k : d.tr) seq.tr_count[k] += 1.0;
  for (std::size_t g = 0; g < ng; ++g) {
    for (std::size_t t = 0; t < nt; ++t) {
      const double v = d.iou[g * nt + t];
      if (v > 0.0) seq.potential[{d.gt[g], d.tr[t]}] += v / (row_sum[g] + col_sum[t] - v);
    }
  }
  return d;
}

// Per localisation threshold alpha: true positives, their summed IoU and the matched identity pairs.
struct HotaMatches {
  std::array<double, HotaMetrics::kAlphas> tp{}, loc{};
  std::array<std::map<std::pair<long, long>, double>, HotaMetrics::kAlphas> pairs;
};

// Per frame the largest total of alignment x IoU (every pair allowed, as TrackEval's linear_sum_assignment);
// pairs that do not overlap score 0 and never count, whatever alpha.
HotaMatches match_hota(const HotaSequence& seq) {
  constexpr int kA = HotaMetrics::kAlphas;
  HotaMatches m;
  for (const HotaFrame& d : seq.frames) {
    const int ng = static_cast<int>(d.gt.size()), nt = static_cast<int>(d.tr.size());
    if (ng == 0 || nt == 0) continue;
    tracking::CostMatrix c(ng, nt, 0.0);
    for (int g = 0; g < ng; ++g) {
      for (int t = 0; t < nt; ++t) {
        const double v = d.iou[static_cast<std::size_t>(g * nt + t)];
        if (v > 0.0) c(g, t) = -seq.alignment(d.gt[static_cast<std::size_t>(g)], d.tr[static_cast<std::size_t>(t)]) * v;
      }
    }
    const tracking::AssignmentResult a = tracking::HungarianSolver().solve(c);
    for (int g = 0; g < ng; ++g) {
      const int t = a.col_for_row[static_cast<std::size_t>(g)];
      if (t < 0) continue;
      const double v = d.iou[static_cast<std::size_t>(g * nt + t)];
      for (int k = 0; k < kA; ++k) {
        const double alpha = 0.05 * (k + 1);
        if (v < alpha - 1e-12) break;  // alphas rise: no larger one can match either
        m.tp[k] += 1.0;
        m.loc[k] += v;
        m.pairs[k][{d.gt[static_cast<std::size_t>(g)], d.tr[static_cast<std::size_t>(t)]}] += 1.0;
      }
    }
  }
  return m;
}

}  // namespace

HotaMetrics hota_metrics(const std::vector<EvalFrame>& frames, const std::vector<FrameEvaluation>& evaluations) {
  if (frames.size() != evaluations.size()) {
    throw std::invalid_argument("hota_metrics: " + std::to_string(frames.size()) + " frames but " +
                                std::to_string(evaluations.size()) + " evaluations");
  }
  IdentityKeys gt_keys, track_keys;
  HotaSequence seq;
  for (std::size_t f = 0; f < frames.size(); ++f) {
    const FrameEvaluation& e = evaluations[f];
    if (e.gt_counted.size() != frames[f].ground_truth.size() || e.reported_counted.size() != frames[f].reported.size()) {
      throw std::invalid_argument("hota_metrics: evaluation " + std::to_string(f) + " does not belong to its frame");
    }
    seq.frames.push_back(collect_hota_frame(frames[f], e, gt_keys, track_keys, seq));
  }

  HotaMetrics h;
  double total_gt = 0.0, total_tr = 0.0;
  for (const auto& [k, c] : seq.gt_count) total_gt += c;
  for (const auto& [k, c] : seq.tr_count) total_tr += c;
  if (total_gt + total_tr == 0.0) return h;

  constexpr int kA = HotaMetrics::kAlphas;
  const HotaMatches m = match_hota(seq);
  double hota_sum = 0.0, det_sum = 0.0, ass_sum = 0.0, loc_sum = 0.0;
  int loc_alphas = 0;
  for (int k = 0; k < kA; ++k) {
    const double fn = total_gt - m.tp[k], fp = total_tr - m.tp[k];
    const double det_a = m.tp[k] / (m.tp[k] + fn + fp);
    double ass_a = 0.0;
    for (const auto& [pair, n] : m.pairs[k]) {
      ass_a += n * n / (seq.gt_count.at(pair.first) + seq.tr_count.at(pair.second) - n);
    }
    ass_a = m.tp[k] > 0.0 ? ass_a / m.tp[k] : 0.0;
    h.hota_at[static_cast<std::size_t>(k)] = std::sqrt(det_a * ass_a);
    hota_sum += h.hota_at[static_cast<std::size_t>(k)];
    det_sum += det_a;
    ass_sum += ass_a;
    if (m.tp[k] > 0.0) {
      loc_sum += m.loc[k] / m.tp[k];
      ++loc_alphas;
    }
  }
  h.hota = hota_sum / kA;
  h.det_a = det_sum / kA;
  h.ass_a = ass_sum / kA;
  h.loc_a = loc_alphas > 0 ? loc_sum / loc_alphas : 0.0;
  return h;
}

SequenceMetrics summarise_sequence(const std::string& name, const std::vector<EvalFrame>& frames,
                                   const std::vector<FrameEvaluation>& evaluations, double min_iou) {
  SequenceMetrics s;
  s.name = name;
  s.frames = static_cast<int>(evaluations.size());
  s.mot = mot_metrics(frames, evaluations, min_iou);
  s.hota = hota_metrics(frames, evaluations);
  s.tp = s.mot.tp;
  s.fp = s.mot.fp;
  s.fn = s.mot.fn;
  s.ground_truth = s.mot.ground_truth;
  s.has_obstacles = s.ground_truth > 0;
  s.afp = s.frames > 0 ? static_cast<double>(s.fp) / s.frames : 0.0;
  const long denom = 2 * s.tp + s.fp + s.fn;
  s.f_score = denom > 0 ? 2.0 * static_cast<double>(s.tp) / static_cast<double>(denom) : 1.0;
  return s;
}

MeanStd mean_std(const std::vector<double>& values) {
  MeanStd r;
  r.count = static_cast<int>(values.size());
  if (values.empty()) return r;
  double sum = 0.0;
  for (double v : values) sum += v;
  r.mean = sum / r.count;
  if (r.count > 1) {
    double ss = 0.0;
    for (double v : values) ss += (v - r.mean) * (v - r.mean);
    r.std = std::sqrt(ss / (r.count - 1));
  }
  return r;
}

Table1Summary summarise_table1(const std::vector<SequenceMetrics>& sequences) {
  Table1Summary out;
  for (bool with : {true, false}) {
    std::vector<double> afp, f, fn, mota, idf1, idsw, hota;
    for (const SequenceMetrics& s : sequences) {
      if (s.has_obstacles != with) continue;
      afp.push_back(s.afp);
      f.push_back(s.f_score);
      fn.push_back(static_cast<double>(s.fn));
      if (s.mot.mota) mota.push_back(*s.mot.mota);
      if (s.mot.idf1) idf1.push_back(*s.mot.idf1);
      idsw.push_back(static_cast<double>(s.mot.id_switches));
      if (s.hota.hota) hota.push_back(*s.hota.hota);
    }
    SubsetSummary& sub = with ? out.with_obstacles : out.without_obstacles;
    sub.sequences = static_cast<int>(afp.size());
    sub.afp = mean_std(afp);
    sub.f_score = mean_std(f);
    sub.fn = mean_std(fn);
    sub.mota = mean_std(mota);
    sub.idf1 = mean_std(idf1);
    sub.id_switches = mean_std(idsw);
    sub.hota = mean_std(hota);
  }
  return out;
}

namespace {

std::string pm(const MeanStd& v, int precision) {
  if (v.count == 0) return "n/a";
  char buf[96];
  std::snprintf(buf, sizeof buf, "%.*f ± %.*f", precision, v.mean, precision, v.std);
  return buf;
}

}  // namespace

std::string format_table1_markdown(const std::vector<Table1Row>& rows, const Table1Format& format) {
  std::ostringstream s;
  s << "| method | aFP (with obstacles) | F-score (with obstacles) | FN (with obstacles) |";
  if (format.mot_columns) {
    s << " MOTA (with obstacles) | IDF1 (with obstacles) | IDSW (with obstacles) | HOTA (with obstacles) |";
  }
  s << " aFP (without obstacles) |\n";
  s << "|---|---|---|---|";
  if (format.mot_columns) s << "---|---|---|---|";
  s << "---|\n";
  int with_n = -1, without_n = -1;
  bool consistent = true;
  for (const Table1Row& r : rows) {
    const SubsetSummary& w = r.summary.with_obstacles;
    const SubsetSummary& wo = r.summary.without_obstacles;
    s << "| " << r.name << " | " << pm(w.afp, format.precision) << " | " << pm(w.f_score, format.precision) << " | "
      << pm(w.fn, format.precision) << " |";
    if (format.mot_columns) {
      s << " " << pm(w.mota, format.precision) << " | " << pm(w.idf1, format.precision) << " | "
        << pm(w.id_switches, format.precision) << " | " << pm(w.hota, format.precision) << " |";
    }
    s << " " << pm(wo.afp, format.precision) << " |\n";
    if (with_n >= 0 && (with_n != w.sequences || without_n != wo.sequences)) consistent = false;
    with_n = w.sequences;
    without_n = wo.sequences;
  }
  if (!rows.empty()) {
    s << "\n";
    if (consistent) {
      s << "Sequences with obstacles: " << with_n << "; without obstacles: " << without_n
        << ". Mean ± sample standard deviation over sequences.\n";
    } else {
      s << "Rows were computed over different sequence splits. Mean ± sample standard deviation over sequences.\n";
    }
  }
  return s.str();
}

}  // namespace tidewatch::eval
