#include "varp/studies/engine/context.hpp"

namespace varp::engine {

void Context::begin(const std::string& study, const std::string& fingerprint) {
  if (resume_dir_) evaluator_ = std::make_unique<Evaluator>(study, *resume_dir_, fingerprint, jobs_, progress_);
}

void Context::finish() {
  if (evaluator_) evaluator_->finish();
}

}  // namespace varp::engine
