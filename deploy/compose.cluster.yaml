# A cluster: PostgreSQL and three mscd sharing one database and one data
# directory (docs/cluster.md, "Running a cluster"). From the repository root:
#   head -c 32 /dev/urandom | base64 > msc-token; chmod 600 msc-token
#   head -c 24 /dev/urandom | base64 | tr -d '/+=' > pg-password
#   printf 'db:5432:msc:msc:%s\n' "$(cat pg-password)" > msc-pgpass
#   chmod 600 pg-password msc-pgpass
#   docker compose -f deploy/compose.cluster.yaml up -d --build   (or podman-compose)
#   msc-client --server 127.0.0.1:7341 --token-file msc-token stats
# Clients may use any of the three ports (7341-7343): jobs, results, list,
# status and stats are the cluster's, whichever daemon answers. Here the
# data directory is one volume on one host; across hosts it must be a
# shared filesystem (NFS, CephFS, ...) mounted at the same path on each.
# The database password reaches mscd only as a libpq password file (a
# secret, mode 0400, the mscd user's): never on a command line or in the
# environment, where `ps` and `inspect` show it.
services:
  db:
    image: postgres:15
    environment:
      POSTGRES_DB: msc
      POSTGRES_USER: msc
      POSTGRES_PASSWORD_FILE: /run/secrets/pg-password
    secrets: [pg-password]
    volumes: [pg-data:/var/lib/postgresql/data]
    healthcheck:
      test: ["CMD", "pg_isready", "-U", "msc", "-d", "msc"]
      interval: 5s
      retries: 10

  mscd1: &mscd
    build: {context: .., dockerfile: deploy/Containerfile}
    image: mscd
    depends_on: {db: {condition: service_healthy}}
    # appended to the image's entry point (listen, data dir, token)
    command: ["--database", "host=db dbname=msc user=msc passfile=/run/secrets/msc-pgpass",
              "--worker-name", "mscd1"]
    secrets:
      - {source: msc-token, uid: "7341", mode: 0400}
      - {source: msc-pgpass, uid: "7341", mode: 0400}
    volumes: [msc-data:/var/lib/msc]
    ports: ["7341:7341"]
    restart: on-failure
  mscd2:
    <<: *mscd
    command: ["--database", "host=db dbname=msc user=msc passfile=/run/secrets/msc-pgpass",
              "--worker-name", "mscd2"]
    ports: ["7342:7341"]
  mscd3:
    <<: *mscd
    command: ["--database", "host=db dbname=msc user=msc passfile=/run/secrets/msc-pgpass",
              "--worker-name", "mscd3"]
    ports: ["7343:7341"]

secrets:
  msc-token: {file: ../msc-token}
  msc-pgpass: {file: ../msc-pgpass}
  pg-password: {file: ../pg-password}

volumes:
  pg-data: {}
  msc-data: {}
