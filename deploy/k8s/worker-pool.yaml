# A pool of rdip simulation workers with the Fast DDS discovery server (deploy/README.md).
# The learner and the replay buffer run on a host of their own (deploy/host/plane-host.sh
# learner, or the systemd units) and join the same discovery server. Secured instead
# (docs/security.md: no discovery server then), set `bus_args` below to the learner host's
# address and --security, create the Secret rdip-security from the folder `rdip security init
# DIR --roles training` made (the command under `rdip-security` below), and drop the discovery
# server's Deployment. Not tried on a cluster here.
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
  # The workers' bus options: through the discovery server (unsecured), or secured by the
  # learner host's address:
  #   bus_args: "--peers 192.0.2.10 --security /etc/rdip/security"
  bus_args: "--discovery-server 192.0.2.20:11811"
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
            - name: RDIP_BUS_ARGS
              valueFrom: {configMapKeyRef: {name: rdip-plane, key: bus_args}}
            # The pod's own name (rdip-sim-worker-K): with hostNetwork, HOSTNAME is the node's.
            - name: POD_NAME
              valueFrom: {fieldRef: {fieldPath: metadata.name}}
          # The pod's ordinal is the worker index k (names sim_worker/k, seeds seed + k * envs).
          command: ["/bin/sh", "-c",
                    "exec /usr/local/bin/sim_worker --config /etc/rdip-config/sim_worker.toml --index ${POD_NAME##*-} $RDIP_BUS_ARGS"]
          resources:
            requests: {cpu: "1", memory: 256Mi}
            limits: {cpu: "1", memory: 512Mi}
          volumeMounts:
            - {name: config, mountPath: /etc/rdip-config}
            - {name: security, mountPath: /etc/rdip/security, readOnly: true}
      volumes:
        - name: config
          configMap: {name: rdip-plane}
        # The worker role's files of the security folder, laid out as `rdip security init` made
        # them; optional: the unsecured pool runs without it. Made from DIR with
        #   kubectl -n rdip create secret generic rdip-security --from-file=ca.pem=DIR/ca.pem \
        #     --from-file=governance.p7s=DIR/governance.p7s --from-file=cert.pem=DIR/worker/cert.pem \
        #     --from-file=key.pem=DIR/worker/key.pem --from-file=permissions.p7s=DIR/worker/permissions.p7s
        - name: security
          secret:
            secretName: rdip-security
            optional: true
            defaultMode: 0400
            items:
              - {key: ca.pem, path: ca.pem}
              - {key: governance.p7s, path: governance.p7s}
              - {key: cert.pem, path: worker/cert.pem}
              - {key: key.pem, path: worker/key.pem}
              - {key: permissions.p7s, path: worker/permissions.p7s}
