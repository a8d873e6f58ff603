# An image for the cluster jobs: the binary alone (parameters and shipped scenarios are
# compiled in). Build from the repository root:
#   docker build -f tools/cluster/Dockerfile -t firedrone-sitl:latest .
FROM rust:1.88-bookworm AS build
WORKDIR /src
COPY Cargo.toml Cargo.lock ./
COPY src src
COPY mavlink mavlink
COPY params params
COPY benches benches
RUN cargo install --locked --path . --root /out

FROM debian:bookworm-slim
COPY --from=build /out/bin/firedrone-sitl /usr/local/bin/firedrone-sitl
ENTRYPOINT ["firedrone-sitl"]
