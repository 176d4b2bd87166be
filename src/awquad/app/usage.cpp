#include "awquad/app/usage.hpp"

#include <fmt/format.h>

#include <vector>

#include "awquad/math/error.hpp"

namespace awquad::app {

namespace {

// A mistyped name is suggested when it is this close (edit distance): "papr" -> "paper",
// "--otu" -> "--out", but not "fly" -> "run". Stricter than did_you_mean()'s bound for
// scenario keys, because command and option names are short.
std::size_t suggestion_distance(const std::string& typed) {
  return std::max<std::size_t>(2, typed.size() / 3);
}

std::vector<std::string> command_names(CLI::App& app) {
  std::vector<std::string> names;
  for (const CLI::App* c : app.get_subcommands([](const CLI::App*) { return true; }))
    names.push_back(c->get_name());
  return names;
}

std::vector<std::string> option_names(CLI::App& cmd) {
  std::vector<std::string> names;
  for (const CLI::Option* o : cmd.get_options()) {
    for (const std::string& l : o->get_lnames()) names.push_back("--" + l);
    for (const std::string& s : o->get_snames()) names.push_back("-" + s);
  }
  return names;
}

std::string suggestion(const std::string& typed, const std::vector<std::string>& valid) {
  const auto best = nearest_match(typed, valid, suggestion_distance(typed));
  return best ? fmt::format("; did you mean '{}'?", *best) : std::string();
}

// "awquad run", "awquad" for the top level.
std::string command_path(const CLI::App* cmd) {
  std::string path;
  for (; cmd->get_parent(); cmd = cmd->get_parent()) path = " " + cmd->get_name() + path;
  return "awquad" + path;
}

}  // namespace

UsageError usage_error(CLI::App& app, const CLI::ParseError& e) {
  // The chain of parsed commands, outermost first.
  std::vector<CLI::App*> chain{&app};
  while (!chain.back()->get_subcommands().empty()) chain.push_back(chain.back()->get_subcommands().front());
  const auto hint_for = [](const CLI::App* cmd) {
    return cmd->get_parent() ? fmt::format("Run '{} --help' for its options.", command_path(cmd))
                             : std::string("Run 'awquad --help' for the commands.");
  };
  const std::string help_hint = hint_for(chain.back());

  if (chain.size() == 1 && dynamic_cast<const CLI::RequiredError*>(&e)) {
    const std::vector<std::string> names = command_names(app);
    const std::vector<std::string> rest = app.remaining();
    if (rest.empty() || rest.front().rfind('-', 0) == 0)
      return {fmt::format("a command is required: {}", fmt::join(names, ", ")), help_hint};
    const std::string& typed = rest.front();
    const std::string near = suggestion(typed, names);
    return {fmt::format("unknown command '{}'{}", typed,
                        near.empty() ? fmt::format("; the commands are: {}", fmt::join(names, ", "))
                                     : near),
            help_hint};
  }
  if (dynamic_cast<const CLI::ExtrasError*>(&e)) {
    // The innermost command that was left arguments it does not know.
    for (auto it = chain.rbegin(); it != chain.rend(); ++it) {
      const std::vector<std::string> rest = (*it)->remaining();
      if (rest.empty()) continue;
      const std::string& arg = rest.front();
      if (arg.rfind('-', 0) != 0)
        return {fmt::format("unexpected argument '{}' for '{}'", arg, command_path(*it)), hint_for(*it)};
      const std::string name = arg.substr(0, arg.find('='));
      return {fmt::format("unknown option '{}' for '{}'{}", name, command_path(*it),
                          suggestion(name, option_names(**it))),
              hint_for(*it)};
    }
  }
  if (dynamic_cast<const CLI::ExcludesError*>(&e))  // "--case excludes --cases"
    return {fmt::format("{}: give one of them", e.what()), help_hint};
  return {e.what(), help_hint};
}

void drop_empty_defaults(CLI::App& app) {
  for (CLI::Option* o : app.get_options())
    if (o->get_default_str() == "[]") o->default_str("");
  for (CLI::App* c : app.get_subcommands([](const CLI::App*) { return true; }))
    drop_empty_defaults(*c);
}

}  // namespace awquad::app
