# Local runs with Docker Compose (or podman-compose), from the repository root:
#
#   docker compose -f docker/compose.yaml up --build                  # one instance on localhost:8080
#   docker compose -f docker/compose.yaml --profile scale up --build  # plus 3 replicas behind nginx on :8081
#
# Configuration is by environment only (README "Configuration"); override here or with an .env file.

x-multibody: &multibody
  image: multibody:latest
  build:
    context: ..
    dockerfile: docker/Dockerfile
  environment:
    MULTIBODY_ADDR: "0.0.0.0:8080"
    MULTIBODY_WORKERS: "${MULTIBODY_WORKERS:-2}"
    MULTIBODY_QUEUE: "${MULTIBODY_QUEUE:-64}"
    MULTIBODY_DEADLINE_MS: "${MULTIBODY_DEADLINE_MS:-30000}"
    MULTIBODY_LOG_FORMAT: "${MULTIBODY_LOG_FORMAT:-json}"
    MULTIBODY_API_TOKEN: "${MULTIBODY_API_TOKEN:-}"
    RUST_LOG: "${RUST_LOG:-info}"
  read_only: true
  tmpfs:
    - /tmp
  security_opt:
    - no-new-privileges:true
  cap_drop:
    - ALL
  # SIGTERM drains in-flight solves, which never outlive MULTIBODY_DEADLINE_MS (30 s by default).
  stop_signal: SIGTERM
  stop_grace_period: 40s
  healthcheck:
    test: ["CMD", "curl", "-fsS", "-o", "/dev/null", "http://127.0.0.1:8080/healthz"]
    interval: 10s
    timeout: 3s
    start_period: 5s
    retries: 3
  restart: unless-stopped

services:
  multibody:
    <<: *multibody
    ports:
      - "127.0.0.1:8080:8080"
    deploy:
      resources:
        limits:
          cpus: "2"
          memory: 1g
        reservations:
          cpus: "1"
          memory: 256m

  # Scale-out demo: `--profile scale` starts N replicas (MULTIBODY_REPLICAS, default 3) with no published
  # port, and nginx on localhost:8081 balancing across them.
  replica:
    <<: *multibody
    profiles: ["scale"]
    deploy:
      replicas: ${MULTIBODY_REPLICAS:-3}
      resources:
        limits:
          cpus: "1"
          memory: 512m
    environment:
      MULTIBODY_ADDR: "0.0.0.0:8080"
      MULTIBODY_WORKERS: "1"
      MULTIBODY_QUEUE: "${MULTIBODY_QUEUE:-64}"
      MULTIBODY_DEADLINE_MS: "${MULTIBODY_DEADLINE_MS:-30000}"
      MULTIBODY_LOG_FORMAT: "${MULTIBODY_LOG_FORMAT:-json}"
      MULTIBODY_API_TOKEN: "${MULTIBODY_API_TOKEN:-}"
      RUST_LOG: "${RUST_LOG:-info}"

  proxy:
    image: nginx:1-alpine
    profiles: ["scale"]
    depends_on:
      replica:
        condition: service_healthy
    ports:
      - "127.0.0.1:8081:8081"
    volumes:
      - ./nginx.conf:/etc/nginx/nginx.conf:ro
    healthcheck:
      test: ["CMD", "wget", "-q", "-O", "/dev/null", "http://127.0.0.1:8081/proxy-healthz"]
      interval: 10s
      timeout: 3s
      retries: 3
    restart: unless-stopped
