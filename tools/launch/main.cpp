// tp-launch STACK.yaml [--group master|teleoperator] [--var NAME=VALUE ...]
#include <spdlog/spdlog.h>

#include "common/config/config.hpp"
#include "common/runtime/cli.hpp"
#include "tools/launch/launcher.hpp"

int main(int argc, char** argv) {
  CLI::App app{"Starts the processes of a stack, restarts crashed ones, stops all on Ctrl-C"};
  tp::CommonOptions common;
  tp::AddCommonOptions(app, &common);
  std::string stack_file, group;
  std::vector<std::string> var_args;
  bool no_prefix = false;
  app.add_option("stack", stack_file, "a stack name in config/stacks/ (loopback, master, teleoperator) or a file")->required();
  app.add_option("--group", group, "start only this group (master, teleoperator)");
  app.add_option("--var", var_args, "NAME=VALUE for ${NAME} in the stack file (repeatable)");
  app.add_flag("--no-prefix", no_prefix, "do not prefix output lines with the process name");
  return tp::RunMain(app, argc, argv, &common, [&] {
    std::map<std::string, std::string> vars;
    for (const auto& v : var_args) {
      const auto eq = v.find('=');
      if (eq == std::string::npos) throw std::runtime_error("--var '" + v + "': expected NAME=VALUE");
      vars[v.substr(0, eq)] = v.substr(eq + 1);
    }
    tp::StackSpec stack = tp::LoadStack(tp::ResolveNamedFile(stack_file, "stacks"), vars);
    if (app.count("--lcm-url")) stack.lcm_url = common.lcm_url;
    tp::Launcher launcher(std::move(stack), {group, !no_prefix});
    return launcher.Run();
  });
}
