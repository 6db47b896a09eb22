"""Unitree's ``unitree_api`` request/response messages, written from the public specification.

Why: on a real G1 the legs belong to Unitree's locomotion service; a client does not command
leg motors, it *asks* the service to walk.  The request goes over DDS as a generic RPC
message — a header (request id, api id, lease, priority, whether a reply is wanted), a JSON
parameter string and an optional binary blob — and the service answers on a response topic
with the same identity and a status code.  The field layout follows the ``unitree_api``
message definitions published in ``unitreerobotics/unitree_sdk2_python`` (BSD-3); the code is
ours.  The type names are the robot's, so the robot's service and our emulator match them.

Topics (the G1's locomotion service is called ``sport``): requests on
:data:`TOPIC_LOCO_REQUEST`, answers on :data:`TOPIC_LOCO_RESPONSE`.  The one api we use is
:data:`API_LOCO_SET_VELOCITY` (parameter ``{"velocity": [vx, vy, omega], "duration": s}``,
see :mod:`.loco`).  These messages carry no CRC in Unitree's definition; :mod:`.loco` checks
what it can instead (the api id, the JSON, finite values).
"""

# no `from __future__ import annotations`: cyclonedds reads the annotations as objects
from dataclasses import dataclass, field

from cyclonedds.idl import IdlStruct
from cyclonedds.idl import annotations as annotate
from cyclonedds.idl.types import int32, int64, sequence, uint8

__all__ = [
    "RequestIdentity_",
    "RequestLease_",
    "RequestPolicy_",
    "RequestHeader_",
    "Request_",
    "ResponseStatus_",
    "ResponseHeader_",
    "Response_",
    "TOPIC_LOCO_REQUEST",
    "TOPIC_LOCO_RESPONSE",
    "API_LOCO_SET_VELOCITY",
    "STATUS_OK",
    "STATUS_API_NOT_IMPLEMENTED",
    "STATUS_BAD_PARAMETER",
]

LOCO_SERVICE = "sport"  #: the G1 locomotion service's name on the RPC topics
TOPIC_LOCO_REQUEST = f"rt/api/{LOCO_SERVICE}/request"
TOPIC_LOCO_RESPONSE = f"rt/api/{LOCO_SERVICE}/response"
API_LOCO_SET_VELOCITY = 7105  #: walk at (vx, vy, omega) for ``duration`` seconds

# status codes of the specification's server side (0 = done)
STATUS_OK = 0
STATUS_API_NOT_IMPLEMENTED = 3203
STATUS_BAD_PARAMETER = 3204


@dataclass
@annotate.final
@annotate.autoid("sequential")
class RequestIdentity_(IdlStruct, typename="unitree_api.msg.dds_.RequestIdentity_"):
    id: int64 = 0  # request id, unique per client (the answer carries it back)
    api_id: int64 = 0


@dataclass
@annotate.final
@annotate.autoid("sequential")
class RequestLease_(IdlStruct, typename="unitree_api.msg.dds_.RequestLease_"):
    id: int64 = 0  # 0: no lease (the locomotion service needs none)


@dataclass
@annotate.final
@annotate.autoid("sequential")
class RequestPolicy_(IdlStruct, typename="unitree_api.msg.dds_.RequestPolicy_"):
    priority: int32 = 0
    noreply: bool = False


@dataclass
@annotate.final
@annotate.autoid("sequential")
class RequestHeader_(IdlStruct, typename="unitree_api.msg.dds_.RequestHeader_"):
    identity: RequestIdentity_ = field(default_factory=RequestIdentity_)
    lease: RequestLease_ = field(default_factory=RequestLease_)
    policy: RequestPolicy_ = field(default_factory=RequestPolicy_)


@dataclass
@annotate.final
@annotate.autoid("sequential")
class Request_(IdlStruct, typename="unitree_api.msg.dds_.Request_"):
    header: RequestHeader_ = field(default_factory=RequestHeader_)
    parameter: str = ""  # JSON
    binary: sequence[uint8] = field(default_factory=list)


@dataclass
@annotate.final
@annotate.autoid("sequential")
class ResponseStatus_(IdlStruct, typename="unitree_api.msg.dds_.ResponseStatus_"):
    code: int32 = 0


@dataclass
@annotate.final
@annotate.autoid("sequential")
class ResponseHeader_(IdlStruct, typename="unitree_api.msg.dds_.ResponseHeader_"):
    identity: RequestIdentity_ = field(default_factory=RequestIdentity_)
    status: ResponseStatus_ = field(default_factory=ResponseStatus_)


@dataclass
@annotate.final
@annotate.autoid("sequential")
class Response_(IdlStruct, typename="unitree_api.msg.dds_.Response_"):
    header: ResponseHeader_ = field(default_factory=ResponseHeader_)
    data: str = ""  # JSON (empty for a velocity request)
    binary: sequence[uint8] = field(default_factory=list)
