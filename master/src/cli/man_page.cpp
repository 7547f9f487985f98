#include "man_page.h"

namespace forage::master {

cli::ManSections MasterManSections() {
  cli::ManSections man;
  man.name_line = "evolve CPFA / MPFA foraging genomes over worker processes, resumably";
  man.examples = {
      {"forage-master evolve configs/demo.textproto --run-dir runs/demo",
       "Evolve the demo setting with one local worker per core."},
      {"forage-master resume runs/demo", "Continue a run after a crash or kill, bit for bit."},
      {"forage-master evolve CONFIG --run-dir RUN --bind tcp://0.0.0.0:5555 --local-workers 0 "
       "--keys KEYS",
       "A master for workers on other machines (forage-worker --connect tcp://HOST:5555 "
       "--keys KEYS)."},
      {"forage-master status runs/demo --follow", "Follow a run generation by generation."},
      {"forage-master export runs/demo --format argos-experiment --out best.argos",
       "The best genome as a CPFA-ARGoS experiment file."},
      {"forage-master report runs/demo --out report.html", "The run report, one HTML page."}};
  man.files = {
      {"RUN_DIR/run.db", "The run store (SQLite): every evaluation, generation and checkpoint."},
      {"RUN_DIR/best.json, best.argos.xml, best.experiment.argos, history.csv",
       "The exports, written when the run finishes."},
      {"RUN_DIR/report.html, replay.html",
       "The run report (rewritten after every generation) and the best genome's replay."},
      {"RUN_DIR/progress.jsonl", "One JSON line per stored generation."},
      {"RUN_DIR/master.log, workers.log", "The master's log and its local workers' output."},
      {"RUN_DIR/lock, endpoint", "The running master's lock, and where it listens."},
      {"RUN_DIR/keys", "The CURVE keys of a loopback run's own workers."}};
  man.environment = {{"FORAGE_WORKER",
                      "The forage-worker to start as local workers (default: the one beside "
                      "forage-master)."},
                     {"FORAGE_SIM",
                      "The forage-sim that writes the replay (default: the one beside "
                      "forage-master)."}};
  man.see_also = {"forage-worker(1)", "forage-sim(1)", "docs/ga.md", "docs/outputs.md"};
  return man;
}

}  // namespace forage::master
