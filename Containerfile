# forage on Debian 12: builds the project, runs its tests and installs it
# into /usr/local, so that the image holds forage-master, forage-worker,
# forage-sim and forage-plot-run on the PATH (and the configs under
# /usr/local/share/forage/configs).
#
#   podman build -t forage -f Containerfile .      # or: docker build -t forage -f Containerfile .
#   podman run --rm forage forage-master --help
#
# For a cluster, turn the image into an Apptainer one (README.md, "Containers").
FROM debian:12
WORKDIR /src/forage
COPY . .
# install-deps needs no sudo as root; the test suite uses loopback only.
RUN rm -rf build build-asan build-bench \
 && scripts/install-deps \
 && scripts/test \
 && cmake --install build --prefix /usr/local \
 && rm -rf build
WORKDIR /work
CMD ["forage-master", "--help"]
