# Reproduction image: Debian 12 with the project's own setup script, built
# and tested at image build time; the default command is the README's main job.
#   docker build -f docker/Dockerfile -t stablebc .
#   docker run --rm -v "$PWD/results:/stablebc/results" stablebc
#   docker run --rm stablebc ./build/stablebc reproduce --task intersection
FROM debian:bookworm
WORKDIR /stablebc
COPY scripts/setup.sh scripts/setup.sh
RUN sh scripts/setup.sh && rm -rf /var/lib/apt/lists/*
COPY . .
RUN sh scripts/build.sh && ctest --test-dir build --output-on-failure -j 2
CMD ["sh", "scripts/run.sh"]
