// graspctl eval --holdout trial: every take of a trial held out together (matcher_eval.hpp evaluate_by_trial).
#include <map>
#include <set>

#include "tools/graspctl/matcher_eval.hpp"

namespace graspd::tools {

core::Result<matcher::EvalReport> evaluate_by_trial(const EvalData& data, const matcher::EvalOptions& options,
                                                    const matcher::ProgressFn& progress) {
  std::map<std::string, std::size_t> takes_of;
  for (const std::string& k : data.trials) ++takes_of[k];
  if (takes_of.size() == data.clips.size()) return matcher::evaluate(data.clips, data.subjects, options, progress);
  if (takes_of.size() < 2) {
    return core::make_error("eval: --holdout trial needs clips of at least two trials (the " +
                            std::to_string(data.clips.size()) + " clips are takes of " + takes_of.begin()->first + ")");
  }
  // The matcher's subject folds hold out every clip of one key and train on the rest: the key is the trial.
  std::vector<matcher::EvalClip> clips = data.clips;
  matcher::EvalSubjects subjects;
  for (std::size_t i = 0; i < clips.size(); ++i) {
    const auto model = data.subjects.find(clips[i].subject);
    if (model == data.subjects.end()) {
      return core::make_error("eval: clip " + clips[i].id + ": no hand model for subject " + clips[i].subject);
    }
    subjects.emplace(data.trials[i], model->second);
    clips[i].subject = data.trials[i];
  }
  matcher::EvalOptions by_key = options;
  by_key.holdout = matcher::Holdout::subject;
  auto report = matcher::evaluate(clips, subjects, by_key, progress);
  if (!report) return report.error();
  report->holdout = matcher::Holdout::trial;
  std::set<std::string> real;
  for (const matcher::EvalClip& c : data.clips) real.insert(c.subject);
  report->subjects = real.size();
  return report;
}

}  // namespace graspd::tools
