# Reproduction image: Debian 12 with the project's own setup script, built
# and tested at image build time; the default command runs the quick profile
# (a subset of the paper's grid, about 30 minutes on 2 cores) into the
# mounted results folder and writes its claims report there.
#   docker build -f docker/Dockerfile -t stablebc .
#   docker run --rm -v "$PWD/results:/stablebc/results" stablebc
#   docker run --rm -v "$PWD/results:/stablebc/results" stablebc sh scripts/run.sh
# sh scripts/check_docker.sh builds it (with docker, or buildah without an
# engine) and checks a reproduction inside against one outside.
FROM debian:bookworm
WORKDIR /stablebc
COPY scripts/setup.sh scripts/setup.sh
RUN sh scripts/setup.sh && rm -rf /var/lib/apt/lists/*
COPY . .
RUN sh scripts/build.sh && ctest --test-dir build --output-on-failure -j 2
CMD ["sh", "-c", "./build/stablebc reproduce --all --profile quick --out results/paper && ./build/stablebc report --from results/paper"]
