//! Lint of the deployment files under docker/: the Kubernetes manifests, compose.yaml, nginx.conf and the
//! Dockerfile parse and carry the fields the deployment relies on (port 8080, probes on /healthz and
//! /readyz, resources, a termination grace period that covers the server's drain, HPA on CPU, PDB), so a
//! typo cannot land. docker/verify.sh checks the image itself, with podman; this test needs nothing.

use serde_json::Value;
use std::collections::BTreeSet;
use std::path::Path;

fn text(path: &str) -> String {
    let full = Path::new(env!("CARGO_MANIFEST_DIR")).join(path);
    std::fs::read_to_string(&full).unwrap_or_else(|e| panic!("{}: {e}", full.display()))
}

/// A YAML file as JSON, with `<<` merge keys applied.
fn yaml(path: &str) -> Value {
    let mut v: serde_norway::Value = serde_norway::from_str(&text(path))
        .unwrap_or_else(|e| panic!("{path} does not parse: {e}"));
    v.apply_merge()
        .unwrap_or_else(|e| panic!("{path}: merge keys: {e}"));
    serde_json::to_value(v).unwrap_or_else(|e| panic!("{path}: not JSON-like: {e}"))
}

fn get<'a>(v: &'a Value, pointer: &str, what: &str) -> &'a Value {
    v.pointer(pointer)
        .unwrap_or_else(|| panic!("{what}: missing {pointer}"))
}

fn str_at<'a>(v: &'a Value, pointer: &str, what: &str) -> &'a str {
    get(v, pointer, what)
        .as_str()
        .unwrap_or_else(|| panic!("{what}: {pointer} is not a string"))
}

fn u64_at(v: &Value, pointer: &str, what: &str) -> u64 {
    get(v, pointer, what)
        .as_u64()
        .unwrap_or_else(|| panic!("{what}: {pointer} is not a whole number"))
}

/// Kubernetes CPU quantity in millicores ("500m", "1", "1.5").
fn millicores(q: &Value) -> u64 {
    let s = match q {
        Value::String(s) => s.clone(),
        Value::Number(n) => n.to_string(),
        other => panic!("cpu quantity {other}"),
    };
    match s.strip_suffix('m') {
        Some(m) => m.parse().unwrap_or_else(|_| panic!("cpu quantity {s}")),
        None => (s
            .parse::<f64>()
            .unwrap_or_else(|_| panic!("cpu quantity {s}"))
            * 1000.0)
            .round() as u64,
    }
}

/// Kubernetes memory quantity in bytes ("256Mi", "1Gi", "512M", "1000").
fn bytes(q: &Value) -> u64 {
    let s = q
        .as_str()
        .map(str::to_owned)
        .unwrap_or_else(|| q.to_string());
    let units: [(&str, u64); 6] = [
        ("Ki", 1 << 10),
        ("Mi", 1 << 20),
        ("Gi", 1 << 30),
        ("K", 1_000),
        ("M", 1_000_000),
        ("G", 1_000_000_000),
    ];
    for (suffix, mult) in units {
        if let Some(n) = s.strip_suffix(suffix) {
            return n
                .parse::<u64>()
                .unwrap_or_else(|_| panic!("memory quantity {s}"))
                * mult;
        }
    }
    s.parse().unwrap_or_else(|_| panic!("memory quantity {s}"))
}

/// Seconds in a compose duration ("40s", "1m30s", "500ms" rounds down).
fn compose_seconds(s: &str) -> u64 {
    let (mut total_ms, mut num) = (0u64, String::new());
    let mut chars = s.chars().peekable();
    while let Some(c) = chars.next() {
        if c.is_ascii_digit() {
            num.push(c);
            continue;
        }
        let n: u64 = num.parse().unwrap_or_else(|_| panic!("duration {s}"));
        num.clear();
        total_ms += match c {
            'h' => n * 3_600_000,
            'm' if chars.peek() == Some(&'s') => {
                chars.next();
                n
            }
            'm' => n * 60_000,
            's' => n * 1000,
            _ => panic!("duration {s}"),
        };
    }
    assert!(num.is_empty(), "duration {s} has no unit");
    total_ms / 1000
}

fn deployment() -> Value {
    yaml("docker/k8s/deployment.yaml")
}

fn container(d: &Value) -> &Value {
    let cs = get(d, "/spec/template/spec/containers", "deployment")
        .as_array()
        .expect("containers list");
    assert_eq!(cs.len(), 1, "one container");
    &cs[0]
}

fn env_of(c: &Value) -> Vec<(String, Option<String>)> {
    c.get("env")
        .and_then(Value::as_array)
        .map(|env| {
            env.iter()
                .map(|e| {
                    let name = e["name"].as_str().expect("env name").to_owned();
                    (
                        name,
                        e.get("value").and_then(Value::as_str).map(str::to_owned),
                    )
                })
                .collect()
        })
        .unwrap_or_default()
}

fn pod_labels(d: &Value) -> &serde_json::Map<String, Value> {
    get(d, "/spec/template/metadata/labels", "deployment")
        .as_object()
        .expect("pod labels")
}

/// Every label of `selector` is on the pods.
fn selects_pods(selector: &Value, d: &Value, what: &str) {
    let sel = selector
        .as_object()
        .unwrap_or_else(|| panic!("{what}: selector is not a map"));
    assert!(!sel.is_empty(), "{what}: empty selector");
    for (k, v) in sel {
        assert_eq!(
            pod_labels(d).get(k),
            Some(v),
            "{what}: selector {k}={v} does not match the pod labels"
        );
    }
}

/// The container port a probe or Service targets (by name or number).
fn resolve_port(c: &Value, port: &Value) -> u64 {
    if let Some(n) = port.as_u64() {
        return n;
    }
    let name = port.as_str().expect("port is a name or a number");
    c["ports"]
        .as_array()
        .expect("ports")
        .iter()
        .find(|p| p["name"] == name)
        .unwrap_or_else(|| panic!("no container port named {name}"))["containerPort"]
        .as_u64()
        .expect("containerPort")
}

#[test]
fn deployment_serves_8080_with_probes_on_healthz_and_readyz() {
    let d = deployment();
    assert_eq!(d["apiVersion"], "apps/v1");
    assert_eq!(d["kind"], "Deployment");
    selects_pods(
        get(&d, "/spec/selector/matchLabels", "deployment"),
        &d,
        "deployment selector",
    );
    let c = container(&d);
    let ports: Vec<u64> = c["ports"]
        .as_array()
        .expect("ports")
        .iter()
        .map(|p| p["containerPort"].as_u64().unwrap())
        .collect();
    assert_eq!(ports, [8080]);
    for (probe, path) in [
        ("livenessProbe", "/healthz"),
        ("readinessProbe", "/readyz"),
        ("startupProbe", "/healthz"),
    ] {
        let p = c.get(probe).unwrap_or_else(|| panic!("no {probe}"));
        assert_eq!(str_at(p, "/httpGet/path", probe), path, "{probe} path");
        assert_eq!(
            resolve_port(c, get(p, "/httpGet/port", probe)),
            8080,
            "{probe} port"
        );
    }
    // The listen address in the env (if set) is the probed port.
    if let Some((_, Some(addr))) = env_of(c).into_iter().find(|(n, _)| n == "MULTIBODY_ADDR") {
        assert!(
            addr.ends_with(":8080"),
            "MULTIBODY_ADDR {addr} is not on port 8080"
        );
    }
}

#[test]
fn deployment_has_requests_and_limits() {
    let d = deployment();
    let c = container(&d);
    let r = &c["resources"];
    for key in ["cpu", "memory"] {
        assert!(r["requests"].get(key).is_some(), "no requests.{key}");
        assert!(r["limits"].get(key).is_some(), "no limits.{key}");
    }
    assert!(
        millicores(&r["requests"]["cpu"]) <= millicores(&r["limits"]["cpu"]),
        "cpu request > limit"
    );
    assert!(
        bytes(&r["requests"]["memory"]) <= bytes(&r["limits"]["memory"]),
        "memory request > limit"
    );
    // Workers default to the node's core count inside a container; the manifest pins them to the CPU limit.
    let workers = env_of(c)
        .into_iter()
        .find(|(n, _)| n == "MULTIBODY_WORKERS")
        .and_then(|(_, v)| v);
    let workers: u64 = workers
        .expect("MULTIBODY_WORKERS is set")
        .parse()
        .expect("MULTIBODY_WORKERS is a number");
    assert!(
        workers * 1000 <= millicores(&r["limits"]["cpu"]).max(1000),
        "more workers than CPUs in the limit"
    );
}

#[test]
fn termination_grace_covers_the_drain() {
    let d = deployment();
    let c = container(&d);
    // In-flight solves finish after SIGTERM; none outlives the compute deadline.
    let deadline_ms = env_of(c)
        .into_iter()
        .find(|(n, _)| n == "MULTIBODY_DEADLINE_MS")
        .and_then(|(_, v)| v)
        .map(|v| v.parse::<u64>().expect("MULTIBODY_DEADLINE_MS is a number"))
        .unwrap_or(multibody::server::Config::default().deadline_ms);
    let pre_stop_s = match c
        .pointer("/lifecycle/preStop/exec/command")
        .and_then(Value::as_array)
    {
        Some(cmd) => {
            assert_eq!(cmd[0], "sleep", "preStop is a sleep");
            cmd[1]
                .as_str()
                .expect("sleep seconds")
                .parse::<u64>()
                .expect("sleep seconds")
        }
        None => 0,
    };
    let grace = u64_at(
        &d,
        "/spec/template/spec/terminationGracePeriodSeconds",
        "deployment",
    );
    let drain_s = deadline_ms.div_ceil(1000);
    assert!(
        grace >= pre_stop_s + drain_s + 5,
        "terminationGracePeriodSeconds {grace} < preStop {pre_stop_s} s + deadline {drain_s} s + 5 s margin"
    );
}

#[test]
fn deployment_is_non_root_and_read_only() {
    let d = deployment();
    let pod = get(&d, "/spec/template/spec", "deployment");
    assert_eq!(
        pod.pointer("/securityContext/runAsNonRoot"),
        Some(&Value::Bool(true))
    );
    // The Dockerfile's USER.
    let uid = u64_at(pod, "/securityContext/runAsUser", "pod securityContext");
    assert!(
        text("docker/Dockerfile")
            .lines()
            .any(|l| l.trim() == format!("USER {uid}:{uid}")),
        "Dockerfile USER is not {uid}"
    );
    let c = container(&d);
    assert_eq!(
        c.pointer("/securityContext/readOnlyRootFilesystem"),
        Some(&Value::Bool(true))
    );
    assert_eq!(
        c.pointer("/securityContext/allowPrivilegeEscalation"),
        Some(&Value::Bool(false))
    );
    let tmp = c["volumeMounts"]
        .as_array()
        .expect("volumeMounts")
        .iter()
        .find(|m| m["mountPath"] == "/tmp")
        .expect("/tmp mounted");
    let vol = pod["volumes"]
        .as_array()
        .expect("volumes")
        .iter()
        .find(|v| v["name"] == tmp["name"])
        .expect("the /tmp volume");
    assert!(vol.get("emptyDir").is_some(), "/tmp is an emptyDir");
}

#[test]
fn env_vars_are_documented_configuration() {
    // A misspelt MULTIBODY_* variable would be silently ignored by the server.
    let readme = text("README.md");
    let config = readme
        .split("\n## Configuration\n")
        .nth(1)
        .expect("README has a Configuration section");
    let config = config.split("\n## ").next().unwrap();
    let documented: BTreeSet<&str> = config
        .split(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
        .filter(|w| w.starts_with("MULTIBODY_"))
        .collect();
    let d = deployment();
    let compose = yaml("docker/compose.yaml");
    let mut used: Vec<String> = env_of(container(&d)).into_iter().map(|(n, _)| n).collect();
    for svc in ["multibody", "replica"] {
        let env = get(&compose, &format!("/services/{svc}/environment"), "compose")
            .as_object()
            .expect("env map");
        used.extend(env.keys().cloned());
    }
    for name in used.iter().filter(|n| n.starts_with("MULTIBODY_")) {
        assert!(
            documented.contains(name.as_str()),
            "{name} is not in README's Configuration"
        );
    }
}

#[test]
fn service_targets_the_pods() {
    let d = deployment();
    let s = yaml("docker/k8s/service.yaml");
    assert_eq!(s["apiVersion"], "v1");
    assert_eq!(s["kind"], "Service");
    selects_pods(&s["spec"]["selector"], &d, "service selector");
    let ports = s["spec"]["ports"].as_array().expect("service ports");
    assert!(!ports.is_empty());
    for p in ports {
        assert_eq!(
            resolve_port(container(&d), &p["targetPort"]),
            8080,
            "service targetPort"
        );
    }
}

#[test]
fn hpa_scales_the_deployment_on_cpu() {
    let d = deployment();
    let h = yaml("docker/k8s/hpa.yaml");
    assert_eq!(h["apiVersion"], "autoscaling/v2");
    assert_eq!(h["kind"], "HorizontalPodAutoscaler");
    let target = &h["spec"]["scaleTargetRef"];
    assert_eq!(target["kind"], "Deployment");
    assert_eq!(target["apiVersion"], d["apiVersion"]);
    assert_eq!(target["name"], d["metadata"]["name"]);
    let (min, max) = (
        u64_at(&h, "/spec/minReplicas", "hpa"),
        u64_at(&h, "/spec/maxReplicas", "hpa"),
    );
    assert!(1 <= min && min <= max, "replicas {min}..{max}");
    let metrics = h["spec"]["metrics"].as_array().expect("hpa metrics");
    let cpu = metrics
        .iter()
        .find(|m| m["type"] == "Resource" && m["resource"]["name"] == "cpu")
        .expect("a cpu Resource metric");
    assert_eq!(cpu["resource"]["target"]["type"], "Utilization");
    let util = u64_at(cpu, "/resource/target/averageUtilization", "hpa cpu target");
    assert!((1..=100).contains(&util));
    // Utilisation is relative to the request, so the container must request CPU.
    assert!(container(&d)["resources"]["requests"].get("cpu").is_some());
}

#[test]
fn pdb_keeps_a_pod_and_lets_drains_proceed() {
    let d = deployment();
    let p = yaml("docker/k8s/pdb.yaml");
    assert_eq!(p["apiVersion"], "policy/v1");
    assert_eq!(p["kind"], "PodDisruptionBudget");
    selects_pods(
        get(&p, "/spec/selector/matchLabels", "pdb"),
        &d,
        "pdb selector",
    );
    let min_available = u64_at(&p, "/spec/minAvailable", "pdb");
    assert!(min_available >= 1);
    let hpa_min = u64_at(&yaml("docker/k8s/hpa.yaml"), "/spec/minReplicas", "hpa");
    assert!(
        min_available < hpa_min,
        "minAvailable {min_available} >= minReplicas {hpa_min} would block every drain"
    );
    assert!(min_available < u64_at(&d, "/spec/replicas", "deployment"));
}

#[test]
fn kustomization_lists_every_manifest() {
    let k = yaml("docker/k8s/kustomization.yaml");
    let listed: BTreeSet<String> = k["resources"]
        .as_array()
        .expect("resources")
        .iter()
        .map(|r| r.as_str().unwrap().to_owned())
        .collect();
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("docker/k8s");
    let on_disk: BTreeSet<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .filter(|n| n.ends_with(".yaml") && n != "kustomization.yaml")
        .collect();
    assert_eq!(listed, on_disk);
}

#[test]
fn compose_service_and_scale_profile() {
    let c = yaml("docker/compose.yaml");
    let deadline_s = multibody::server::Config::default().deadline_ms / 1000;
    let svc = get(&c, "/services/multibody", "compose");
    assert!(
        svc.get("profiles").is_none(),
        "the single service runs without a profile"
    );
    assert!(svc["ports"]
        .as_array()
        .expect("ports")
        .iter()
        .any(|p| p.as_str().unwrap().ends_with(":8080")));
    for name in ["multibody", "replica"] {
        let s = &c["services"][name];
        let test: Vec<&str> = s["healthcheck"]["test"]
            .as_array()
            .expect("healthcheck")
            .iter()
            .map(|t| t.as_str().unwrap())
            .collect();
        assert!(
            test.iter().any(|t| t.ends_with(":8080/healthz")),
            "{name} healthcheck {test:?}"
        );
        assert_eq!(s["read_only"], true, "{name} read_only");
        assert!(
            compose_seconds(s["stop_grace_period"].as_str().expect("stop_grace_period"))
                > deadline_s
        );
        assert!(
            s.pointer("/deploy/resources/limits/cpus").is_some(),
            "{name} cpu limit"
        );
        assert!(
            s.pointer("/deploy/resources/limits/memory").is_some(),
            "{name} memory limit"
        );
    }
    for name in ["replica", "proxy"] {
        assert_eq!(
            c["services"][name]["profiles"],
            serde_json::json!(["scale"]),
            "{name} profile"
        );
    }
    // nginx balances across the `replica` service on the port it listens on, and compose mounts that file.
    let nginx = text("docker/nginx.conf");
    assert!(
        nginx.contains("server replica:8080"),
        "nginx upstream is replica:8080"
    );
    let listen = nginx
        .lines()
        .find_map(|l| l.trim().strip_prefix("listen "))
        .expect("nginx listen");
    let listen = listen.trim_end_matches(';');
    let proxy = &c["services"]["proxy"];
    assert!(proxy["ports"]
        .as_array()
        .unwrap()
        .iter()
        .any(|p| p.as_str().unwrap().ends_with(&format!(":{listen}"))));
    let mount = proxy["volumes"].as_array().unwrap()[0].as_str().unwrap();
    let file = mount.split(':').next().unwrap();
    assert!(
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("docker")
            .join(file)
            .exists(),
        "{file} exists"
    );
    let health = proxy["healthcheck"]["test"]
        .as_array()
        .unwrap()
        .iter()
        .map(|t| t.as_str().unwrap())
        .collect::<Vec<_>>()
        .join(" ");
    let path = health.rsplit(&format!(":{listen}")).next().unwrap();
    assert!(
        nginx.contains(&format!("location = {path}")),
        "proxy healthcheck {path} has an nginx location"
    );
}

#[test]
fn dockerfile_contract() {
    let f = text("docker/Dockerfile");
    let lines: Vec<&str> = f.lines().map(str::trim).collect();
    for needed in [
        "ARG BUILDER_IMAGE=rust:1-bookworm",
        "ARG RUNTIME_IMAGE=debian:bookworm-slim",
        "EXPOSE 8080",
    ] {
        assert!(lines.contains(&needed), "Dockerfile lacks `{needed}`");
    }
    assert!(
        lines.iter().any(|l| l.starts_with("HEALTHCHECK")),
        "no HEALTHCHECK"
    );
    assert!(f.contains("/healthz"), "HEALTHCHECK is not on /healthz");
    assert!(
        lines.iter().any(|l| l.starts_with("ENTRYPOINT [")),
        "ENTRYPOINT in exec form (SIGTERM reaches the server)"
    );
    let stages: Vec<&str> = lines
        .iter()
        .filter(|l| l.starts_with("FROM "))
        .map(|l| l.rsplit(' ').next().unwrap())
        .collect();
    assert_eq!(stages, ["builder", "runtime-base", "prebuilt", "runtime"]);
    // The default target (last stage) is the full build; `prebuilt` takes the host binary, which
    // .dockerignore must let through.
    let ignore = text(".dockerignore");
    assert!(
        ignore.lines().any(|l| l == "target")
            && ignore.lines().any(|l| l == "!target/release/multibody")
    );
    for needed in ["Cargo.toml", "Cargo.lock", "src", "benches", "openapi"] {
        assert!(
            !ignore.lines().any(|l| l == needed),
            ".dockerignore excludes {needed}, which the build needs"
        );
    }
}
