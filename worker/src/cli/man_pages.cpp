#include "forage/worker/cli/man_pages.h"

namespace forage::worker {

cli::ManSections SimManSections() {
  cli::ManSections man;
  man.name_line = "run, render, replay and benchmark CPFA / MPFA foraging trials locally";
  man.examples = {
      {"forage-sim run configs/demo.textproto --set robots=32",
       "Eight trials of the demo setting with 32 robots, each trial's figures and their mean."},
      {"forage-sim run RUN_DIR", "The run's best genome on the run's own stored setting."},
      {"forage-sim run configs/demo.textproto --genome RUN_DIR/best.json --render arena.png",
       "An evolved genome, and a picture of its first trial."},
      {"forage-sim replay configs/demo.textproto --out trial.html",
       "An animated page of one trial (or --out trial.mp4 / trial.gif for a video)."},
      {"forage-sim compare CONFIG --genome A.json --genome B.json",
       "Two genomes on the same 32 placements, with a paired test."},
      {"forage-sim bench configs/paper/scalability/mpfa_r64.textproto",
       "Robot-ticks per second on one thread."}};
  man.files = {{"CONFIG", "An experiment config, a text proto (docs/config.md)."},
               {"RUN_DIR/best.json", "A run's exported genome and its setting (docs/outputs.md)."}};
  man.environment = {{"PATH",
                      "Where rsvg-convert (PNG, PDF pictures) and ffmpeg (videos) are "
                      "looked for."}};
  man.see_also = {"forage-master(1)", "forage-worker(1)", "docs/model.md", "docs/outputs.md"};
  return man;
}

cli::ManSections WorkerManSections() {
  cli::ManSections man;
  man.name_line = "evaluate a forage-master's genomes on this machine's cores";
  man.examples = {
      {"forage-worker --connect tcp://master-host:5555 --threads 0 --keys ~/forage-keys",
       "Work for a master on another host with every core, authenticated by the keys that "
       "forage-master keygen made."},
      {"forage-worker --connect tcp://127.0.0.1:5555 --keys RUN_DIR/keys --exit-when-done",
       "Join a loopback run by hand, and leave when it finishes."}};
  man.files = {{"KEYS_DIR/master.key", "The master's public CURVE key (forage-master keygen)."},
               {"KEYS_DIR/worker.key_secret",
                "This worker's secret CURVE key; readable by its owner only."}};
  man.see_also = {"forage-master(1)", "forage-sim(1)", "proto/PROTOCOL.md"};
  return man;
}

}  // namespace forage::worker
