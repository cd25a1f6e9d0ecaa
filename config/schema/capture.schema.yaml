$schema: "https://json-schema.org/draft/2020-12/schema"
$id: capture.schema.yaml
title: capture block (to be completed by the capture stage)
type: object
