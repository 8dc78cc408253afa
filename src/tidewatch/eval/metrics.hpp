#pragma once
// Sequence metrics of paper 002 (aFP, F-score, FN; Table 1), their mean and standard deviation
// over sequences split by presence of obstacles, multi-object tracking metrics (MOTA, identity
// switches, IDF1) on the same matches, and the markdown formatter for Table 1 rows.
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "tidewatch/eval/protocol.hpp"

namespace tidewatch::eval {

struct MotMetrics {
  long ground_truth = 0;         ///< counted ground-truth boxes over all frames
  long tp = 0;
  long fp = 0;
  long fn = 0;
  long id_switches = 0;          ///< a ground-truth identity matched to a different track id than at its last match
  std::optional<double> mota;    ///< 1 - (FN + FP + IDSW) / GT; undefined when GT = 0
  std::optional<double> motp_iou;  ///< mean IoU of the matches; undefined without matches
  long idtp = 0;
  long idfp = 0;
  long idfn = 0;
  std::optional<double> idf1;    ///< 2 IDTP / (2 IDTP + IDFP + IDFN); undefined when nothing at all
};

/// CLEAR-MOT counts and IDSW from the per-frame matches; IDF1 from a global optimal (Hungarian)
/// one-to-one matching of ground-truth identities to track identities maximising the number of
/// frames in which the two overlap with IoU >= min_iou (counted boxes only). Ground-truth boxes with
/// id -1 and reports with track_id -1 are each treated as an identity of their own.
/// `frames` and `evaluations` must have the same length (throws std::invalid_argument otherwise).
MotMetrics mot_metrics(const std::vector<EvalFrame>& frames, const std::vector<FrameEvaluation>& evaluations,
                       double min_iou);

/// HOTA (Luiten et al., "HOTA: A Higher Order Metric for Evaluating Multi-Object Tracking", IJCV 2020),
/// computed as the authors' TrackEval does: per frame one optimal matching of counted ground truth to
/// counted reports maximising IoU weighted by the sequence-level alignment of their identities, then,
/// for each localisation threshold alpha = 0.05, 0.10, ..., 0.95, the matches with IoU >= alpha give
/// DetA = TP / (TP + FN + FP) and AssA = mean over TPs of the identities' association IoU
/// |TPA| / (|TPA| + |FNA| + |FPA|); HOTA_alpha = sqrt(DetA AssA), and every score is the mean over alpha.
struct HotaMetrics {
  static constexpr int kAlphas = 19;
  std::optional<double> hota;  ///< undefined when there is neither ground truth nor a report
  double det_a = 0.0;
  double ass_a = 0.0;
  double loc_a = 0.0;  ///< mean IoU of the matches, averaged over the alphas that have matches (0 if none)
  std::array<double, kAlphas> hota_at{};  ///< HOTA_alpha, alpha = 0.05 (k + 1)
};

/// Uses the counted boxes of each evaluation (EvalFrame ground truth / reports with
/// gt_counted / reported_counted set). Same identity rules as mot_metrics. Throws
/// std::invalid_argument if `frames` and `evaluations` do not belong together.
HotaMetrics hota_metrics(const std::vector<EvalFrame>& frames, const std::vector<FrameEvaluation>& evaluations);

struct SequenceMetrics {
  std::string name;
  int frames = 0;
  long tp = 0;
  long fp = 0;
  long fn = 0;
  long ground_truth = 0;        ///< counted ground-truth boxes
  bool has_obstacles = false;   ///< at least one counted ground-truth box (paper: "detectable objects")
  double afp = 0.0;             ///< false positives per frame
  /// 2 TP / (2 TP + FP + FN); 1 when that is 0 / 0 (nothing to find, nothing reported).
  double f_score = 0.0;
  MotMetrics mot;
  HotaMetrics hota;
};

/// Sums a sequence's frame evaluations (MOT metrics included; `frames` are the inputs).
SequenceMetrics summarise_sequence(const std::string& name, const std::vector<EvalFrame>& frames,
                                   const std::vector<FrameEvaluation>& evaluations, double min_iou);

struct MeanStd {
  double mean = 0.0;
  double std = 0.0;  ///< sample standard deviation (n - 1), 0 for fewer than 2 values
  int count = 0;
};
MeanStd mean_std(const std::vector<double>& values);

struct SubsetSummary {
  int sequences = 0;
  MeanStd afp;
  MeanStd f_score;
  MeanStd fn;
  MeanStd mota;  ///< over sequences where MOTA is defined
  MeanStd idf1;
  MeanStd id_switches;
  MeanStd hota;  ///< over sequences where HOTA is defined
};

struct Table1Summary {
  SubsetSummary with_obstacles;
  SubsetSummary without_obstacles;
};
Table1Summary summarise_table1(const std::vector<SequenceMetrics>& sequences);

struct Table1Row {
  std::string name;  ///< e.g. "detections", "Munkres algorithm (alpha = 1)", "Munkres+depth fingerprint"
  Table1Summary summary;
};

struct Table1Format {
  int precision = 4;          ///< digits after the decimal point (the paper prints 4)
  bool mot_columns = false;   ///< add MOTA, IDF1, IDSW and HOTA (with obstacles)
};

/// Markdown table with the paper's columns: with obstacles aFP, F-score, FN (mean +- std), without
/// obstacles aFP; "n/a" for an empty subset; a last line gives the number of sequences per subset.
std::string format_table1_markdown(const std::vector<Table1Row>& rows, const Table1Format& format = {});

}  // namespace tidewatch::eval
