# A pool of rdip simulation workers with the Fast DDS discovery server (deploy/README.md).
# The learner and the replay buffer run on a host of their own (deploy/host/plane-host.sh
# learner, or the systemd units) and join the same discovery server.
# DDS sends to the addresses participants announce, so the pods use the host network: every
# node's address must be reachable from the learner host and from the other nodes (UDP).
# Image: any image holding the rdip binaries in /usr/local/bin and the QoS file in /etc/rdip
# (build it from this repository; none is published).
apiVersion: v1
kind: Namespace
metadata:
  name: rdip
---
apiVersion: v1
kind: ConfigMap
metadata:
  name: rdip-plane
  namespace: rdip
data:
  # The discovery server's address as the learner host and the workers reach it: the node
  # that runs it (see the nodeSelector below), port 11811.
  discovery: "192.0.2.20:11811"
  sim_worker.toml: |
    domain = 0
    participant-profile = "rdip_participant_network"
    envs = 16
    seed = 0
    actor-hidden = "256,256"
    cvode-fraction = 0.01
---
apiVersion: apps/v1
kind: Deployment
metadata:
  name: rdip-discovery
  namespace: rdip
spec:
  replicas: 1
  selector:
    matchLabels: {app: rdip-discovery}
  template:
    metadata:
      labels: {app: rdip-discovery}
    spec:
      hostNetwork: true
      nodeSelector:
        rdip/discovery: "true"   # label the node whose address the ConfigMap names
      containers:
        - name: discovery
          image: rdip:latest
          command: ["/usr/bin/fast-discovery-server", "-i", "0", "-l", "0.0.0.0", "-p", "11811"]
---
apiVersion: apps/v1
kind: StatefulSet
metadata:
  name: rdip-sim-worker
  namespace: rdip
spec:
  serviceName: rdip-sim-worker
  replicas: 8
  podManagementPolicy: Parallel
  selector:
    matchLabels: {app: rdip-sim-worker}
  template:
    metadata:
      labels: {app: rdip-sim-worker}
    spec:
      hostNetwork: true
      terminationGracePeriodSeconds: 30   # SIGTERM: the worker deletes its participant and exits
      containers:
        - name: sim-worker
          image: rdip:latest
          env:
            - {name: RDIP_QOS_PROFILES, value: /etc/rdip/rdip_fastdds_profiles.xml}
            - name: RDIP_DISCOVERY
              valueFrom: {configMapKeyRef: {name: rdip-plane, key: discovery}}
            # The pod's own name (rdip-sim-worker-K): with hostNetwork, HOSTNAME is the node's.
            - name: POD_NAME
              valueFrom: {fieldRef: {fieldPath: metadata.name}}
          # The pod's ordinal is the worker index k (names sim_worker/k, seeds seed + k * envs).
          command: ["/bin/sh", "-c",
                    "exec /usr/local/bin/sim_worker --config /etc/rdip-config/sim_worker.toml --index ${POD_NAME##*-} --discovery-server $RDIP_DISCOVERY"]
          resources:
            requests: {cpu: "1", memory: 256Mi}
            limits: {cpu: "1", memory: 512Mi}
          volumeMounts:
            - {name: config, mountPath: /etc/rdip-config}
      volumes:
        - name: config
          configMap: {name: rdip-plane}
