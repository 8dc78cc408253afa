#pragma once
// MODD2 annotations (io::read_modd2_annotation) as the evaluation's ground truth.
#include "tidewatch/eval/protocol.hpp"
#include "tidewatch/io/modd2_annotations.hpp"

namespace tidewatch::eval {

/// The evaluation's input for one annotated frame: its boxes (no distance, no identity) and its sea edge.
EvalFrame eval_frame_from_modd2(const io::Modd2Annotation& annotation);

}  // namespace tidewatch::eval
