#include "recipe/state.h"

#include <array>
#include <sstream>

#include "core/format.h"

namespace rdip::recipe {

namespace {

constexpr std::array<const char*, 6> kStageNames = {"tqc", "dagger", "planner", "es", "report", "done"};

std::string number(double v) { return format_number(v, 17); }

Result<double> number_field(const std::string& value, const std::string& what) {
  const auto v = number_in(value);
  if (!v) return Error{what + ": not a number: '" + value + "'"};
  return *v;
}

std::vector<std::string> split(const std::string& line, char sep) {
  std::vector<std::string> out(1);
  for (char c : line) {
    if (c == sep)
      out.emplace_back();
    else
      out.back() += c;
  }
  return out;
}

constexpr const char* kCandidatesHeader =
    "stage,id,file,wall_s,alone_cell,alone_reward,deployed_cell,deployed_reward,spread_cell";

}  // namespace

const char* stage_name(Stage s) { return kStageNames[static_cast<std::size_t>(s)]; }

std::string RecipeState::text() const {
  std::ostringstream out;
  out << "stage " << stage_name(stage) << "\n"
      << "elapsed_s " << number(elapsed_s) << "\n"
      << "teacher " << teacher << "\n"
      << "dagger_rounds " << dagger_rounds << "\n"
      << "planner_rounds " << planner_rounds << "\n"
      << "es_part " << es_part << "\n"
      << "budget_spent " << (budget_spent ? 1 : 0) << "\n";
  for (int k = 0; k < kStages; ++k) out << "seconds_" << kStageNames[static_cast<std::size_t>(k)] << " " << number(stage_s[static_cast<std::size_t>(k)]) << "\n";
  return out.str();
}

Result<RecipeState> RecipeState::parse(const std::string& text, const std::string& source) {
  RecipeState s;
  std::istringstream in(text);
  bool has_stage = false, has_seconds = false;
  for (std::string line; std::getline(in, line);) {
    if (line.empty()) continue;
    const std::size_t space = line.find(' ');
    const std::string key = line.substr(0, space), value = space == std::string::npos ? "" : line.substr(space + 1);
    const std::string where = source + ": " + key;
    if (key == "stage") {
      bool known = false;
      for (std::size_t i = 0; i < kStageNames.size(); ++i)
        if (value == kStageNames[i]) s.stage = static_cast<Stage>(i), known = true;
      if (!known) return Error{where + ": unknown stage '" + value + "'"};
      has_stage = true;
    } else if (key == "teacher") {
      s.teacher = value;
    } else if (key == "stopped_by") {  // written before stage_s (never set): ignored
    } else if (key.rfind("seconds_", 0) == 0) {
      bool known = false;
      for (int k = 0; k < kStages; ++k)
        if (key == std::string("seconds_") + kStageNames[static_cast<std::size_t>(k)]) {
          auto v = number_field(value, where);
          if (!v) return Error{v.message()};
          s.stage_s[static_cast<std::size_t>(k)] = *v;
          known = has_seconds = true;
        }
      if (!known) return Error{where + ": unknown key"};
    } else if (key == "elapsed_s" || key == "dagger_rounds" || key == "planner_rounds" || key == "es_part" || key == "budget_spent") {
      auto v = number_field(value, where);
      if (!v) return Error{v.message()};
      if (key == "elapsed_s") s.elapsed_s = *v;
      if (key == "dagger_rounds") s.dagger_rounds = static_cast<int>(*v);
      if (key == "planner_rounds") s.planner_rounds = static_cast<int>(*v);
      if (key == "es_part") s.es_part = static_cast<int>(*v);
      if (key == "budget_spent") s.budget_spent = *v != 0;
    } else {
      return Error{where + ": unknown key"};
    }
  }
  if (!has_stage) return Error{source + ": no stage"};
  if (!has_seconds && s.stage != Stage::kDone && static_cast<int>(s.stage) < kStages)
    s.stage_s[static_cast<std::size_t>(s.stage)] = s.elapsed_s;
  return s;
}

std::string candidates_csv(const std::vector<Candidate>& cs) {
  std::string out = std::string(kCandidatesHeader) + "\n";
  for (const Candidate& c : cs) {
    const Score& s = c.score;
    out += c.stage + "," + std::to_string(c.id) + "," + c.file + "," + number(c.wall_s) + "," + number(s.alone_cell) +
           "," + number(s.alone_reward) + "," + number(s.deployed_cell) + "," + number(s.deployed_reward) + "," +
           number(s.spread_cell) + "\n";
  }
  return out;
}

Result<std::vector<Candidate>> parse_candidates(const std::string& text, const std::string& source) {
  std::vector<Candidate> out;
  std::istringstream in(text);
  std::string line;
  if (!std::getline(in, line) || line != kCandidatesHeader)
    return Error{source + ": not a candidates table (the header is not '" + std::string(kCandidatesHeader) + "')"};
  for (int row = 2; std::getline(in, line); ++row) {
    if (line.empty()) continue;
    const std::vector<std::string> f = split(line, ',');
    const std::string where = source + ": row " + std::to_string(row);
    if (f.size() != 9) return Error{where + ": " + std::to_string(f.size()) + " fields, not 9"};
    Candidate c;
    c.stage = f[0];
    c.file = f[2];
    double* numbers[] = {&c.wall_s, &c.score.alone_cell, &c.score.alone_reward, &c.score.deployed_cell,
                         &c.score.deployed_reward, &c.score.spread_cell};
    auto id = number_field(f[1], where);
    if (!id) return Error{id.message()};
    c.id = static_cast<std::int64_t>(*id);
    for (std::size_t k = 0; k < 6; ++k) {
      auto v = number_field(f[3 + k], where);
      if (!v) return Error{v.message()};
      *numbers[k] = *v;
    }
    out.push_back(c);
  }
  return out;
}

const Candidate* best_candidate(const std::vector<Candidate>& cs, const Bar& bar, const std::string& stage) {
  const Candidate* best = nullptr;
  for (const Candidate& c : cs)
    if ((stage.empty() || c.stage == stage) && (!best || better(c.score, best->score, bar))) best = &c;
  return best;
}

}  // namespace rdip::recipe
