#include "thc/task_stack.h"

#include <algorithm>

#include "core/error.h"

namespace sightline::thc {

const char* to_string(TaskId task) { return kTaskTable[index(task)].name; }

std::optional<TaskId> parse_task(const std::string& name) {
  for (const TaskInfo& t : kTaskTable)
    if (name == t.name) return t.id;
  return std::nullopt;
}

std::vector<std::string> task_name_list() {
  std::vector<std::string> names;
  for (const TaskInfo& t : kTaskTable) names.push_back(t.name);
  return names;
}

std::string task_names() {
  std::string out;
  for (const std::string& name : task_name_list()) out += (out.empty() ? "" : ", ") + name;
  return out;
}

TaskStack paper_task_order() {
  TaskStack stack;
  for (const TaskInfo& t : kTaskTable) stack.push_back(t.id);
  return stack;
}

TaskStack without(const TaskStack& stack, const std::vector<TaskId>& off) {
  TaskStack out;
  for (TaskId t : stack)
    if (std::find(off.begin(), off.end(), t) == off.end()) out.push_back(t);
  return out;
}

bool contains(const TaskStack& stack, TaskId task) { return std::find(stack.begin(), stack.end(), task) != stack.end(); }

void validate_stack(const TaskStack& stack, const std::string& field) {
  for (std::size_t i = 0; i < stack.size(); ++i)
    SIGHTLINE_CHECK(std::find(stack.begin(), stack.begin() + i, stack[i]) == stack.begin() + i, field, ": task '",
                    to_string(stack[i]), "' given twice");
}

}  // namespace sightline::thc
